"""The physics checks of a sampled Lorentzian field, each in float64 and each returning its numbers.

* ``signature_check``: eigenvalues of G at every node; with λ_max = max|λ_i|, an eigenvalue
  with |λ| ≤ margin·λ_max is degenerate (the point is counted as degenerate), otherwise its
  sign counts; a non-degenerate point whose (negatives, positives) ≠ (1, d−1) is a violation.
  With the clamp's eigenvalues μ of H̃ at hand (checkpoints) also the identity
  log|det G| = 2 tr H̃ = 2 Σ μ_i.
* ``separation_check``: for checkpoints the separation of fresh paths under the field, under
  the field frozen at t = 0 and with t reversed; when less than half of log(separation)
  survives freezing t, the separation comes from time (stationarity and staticity themselves
  are ``analysis.stationarity``).
* ``clamp_check``: share of nodes where the spectral radius of H̃ is within 1 % of L(r),
  and whether G_tt at the centre is the clamp's ceiling −exp(2 L(0)) (|G_tt| ≤ ‖E‖² ≤ e^{2L}).
* ``cross_terms``: c_i = G_ti, split at each node into the radial part c·x̂ and the
  tangential part |c − (c·x̂)x̂|.
* ``symmetry_check``: ‖G(Rx) − R̂ G(x) R̂ᵀ‖_F / ‖G(x)‖_F for random rotations R ∈ SO(d−1)
  of the spatial axes (R̂ = 1 ⊕ R), evaluated on the checkpoint directly or interpolated
  (multilinear) on the grid.
"""

from __future__ import annotations

import math

import numpy as np

from analysis.profiles import RadialBins
from analysis.sampled import SampledField

SIGNATURE_MARGIN = 1e-12
SATURATION = 0.99
CEILING_TOL = 0.10
TIME_SHARE = 0.5
MIN_SEPARATION = 1.5  # below this there is no separation whose origin could be asked about


def signature_check(sf: SampledField, margin: float = SIGNATURE_MARGIN) -> dict:
    d = sf.d
    lam = np.linalg.eigvalsh(sf.G)  # (..., d) ascending
    scale = np.abs(lam).max(axis=-1, keepdims=True)
    degenerate = (np.abs(lam) <= margin * scale).any(axis=-1)
    neg = (lam < -margin * scale).sum(axis=-1)
    pos = (lam > margin * scale).sum(axis=-1)
    bad = ~degenerate & ((neg != 1) | (pos != d - 1))
    patterns = {}
    for n_, p_ in zip(neg[bad], pos[bad]):
        key = f"{int(n_)}-{int(p_)}+"
        patterns[key] = patterns.get(key, 0) + 1
    r = np.broadcast_to(sf.radius(), sf.shape)
    out = {"expected": list(sf.signature), "points": int(np.prod(lam.shape[:-1])),
           "violations": int(bad.sum()), "degenerate": int(degenerate.sum()), "margin": margin,
           "violation_patterns": patterns,
           "violation_r_range": [float(r[bad].min()), float(r[bad].max())] if bad.any() else None,
           "min_abs_eigenvalue_ratio": float((np.abs(lam).min(-1) / scale[..., 0]).min()),
           "det_identity": None}
    if sf.mu is not None:
        _, logdet = np.linalg.slogdet(sf.G)
        err = np.abs(logdet - 2.0 * sf.mu.sum(axis=-1))
        out["det_identity"] = {"max_abs_log_error": float(err.max()), "median_abs_log_error": float(np.median(err)),
                               "formula": "log|det G| = 2 tr H~"}
    return out


def separation_check(live, paths: int = 256, seed: int = 0) -> dict:
    """Fresh-path separation mean(neg)/mean(pos) under the checkpoint's field, under the field
    frozen at its t = 0 slice, and with t → −t on every path point (same paths throughout).

    log_share_retained_frozen = log(frozen)/log(fresh) (1: a static field, 0: all of the
    separation comes from time); None when the fresh separation is below 1.5×."""
    import torch

    from lorentz.geometry.cost import path_costs, separation
    from lorentz.spacetime.paths import ingoing_paths, outgoing_paths

    field, fmap, cfg = live.field, live.fmap, live.cfg
    g = torch.Generator().manual_seed(int(seed) * 7907 + 1)
    pos = ingoing_paths(paths, live.d, cfg.paths, g).to(live.device)
    neg = outgoing_paths(paths, live.d, cfg.paths, g).to(live.device)

    def frozen(x):
        x = x.clone()
        x[..., 0] = 0.0
        return field(x, fmap)

    def reversed_t(p):
        p = p.clone()
        p[..., 0] = -p[..., 0]
        return p

    with torch.no_grad():
        live_metric = lambda x: field(x, fmap)  # noqa: E731
        fresh = separation(path_costs(live_metric, pos), path_costs(live_metric, neg))
        froz = separation(path_costs(frozen, pos), path_costs(frozen, neg))
        rev = separation(path_costs(live_metric, reversed_t(pos)), path_costs(live_metric, reversed_t(neg)))
    retained = math.log(froz) / math.log(fresh) if fresh >= MIN_SEPARATION and froz > 0 else None
    return {"paths": paths, "fresh": fresh, "frozen_t0": froz, "t_reversed": rev,
            "log_share_retained_frozen": retained}


def clamp_check(sf: SampledField, g_tt_center: float, g_tt_center_r: float,
                slice_centers: list[float] | None = None) -> dict | None:
    """Clamp saturation and the centre ceiling (median over time, and per slice); None when
    the field carries no clamp data."""
    clamp = sf.meta.get("clamp")
    if clamp is None and sf.mu is None:
        return None
    out: dict = {"saturation_threshold": SATURATION, "saturated_share": None, "saturated_share_core": None}
    if sf.mu is not None and sf.clamp_L is not None:
        rho = np.abs(sf.mu).max(axis=-1)
        sat = rho >= SATURATION * sf.clamp_L
        out["saturated_share"] = float(sat.mean())
        if clamp is not None and clamp.get("kind") == "radial":
            core = np.broadcast_to(sf.radius() < clamp["r_tr"], sat.shape)
            out["saturated_share_core"] = float(sat[core].mean()) if core.any() else None
    if clamp is not None:
        import torch

        from lorentz.geometry.clamp import ClampConfig

        cc = ClampConfig(**clamp)
        L_at = float(cc.scale(torch.tensor(g_tt_center_r, dtype=torch.float64)))
        ceiling = -math.exp(2.0 * L_at)
        gap = abs(g_tt_center - ceiling) / abs(ceiling)
        out.update(L_center=L_at, L_center_r=g_tt_center_r, ceiling=ceiling, center_relative_gap=gap,
                   center_at_ceiling=bool(g_tt_center < 0 and gap <= CEILING_TOL), ceiling_tolerance=CEILING_TOL)
        if slice_centers is not None:
            out["slices_at_ceiling"] = [k for k, g0 in enumerate(slice_centers)
                                        if g0 < 0 and abs(g0 - ceiling) / abs(ceiling) <= CEILING_TOL]
        out["note"] = (f"G_tt at the centre ({g_tt_center:.6g}) is the clamp ceiling -exp(2 L(0)) = {ceiling:.6g} "
                       f"within {100 * gap:.2g}%: a saturated clamp, not geometry" if out["center_at_ceiling"] else
                       f"G_tt at the centre ({g_tt_center:.6g}) is not at the clamp ceiling {ceiling:.6g}")
    return out


def cross_terms(sf: SampledField, bins: RadialBins, far_range: tuple[float, float]) -> dict:
    x = sf.spatial_points()  # (N_1, …, d−1)
    r = np.linalg.norm(x, axis=-1)
    inside = bins.labels >= 0
    c = sf.G[..., 0, 1:][:, inside]  # (T, P, d−1)
    xs, rs = x[inside], r[inside]
    off = rs > 0.5 * bins.width
    xhat = np.where(off[:, None], xs / np.where(off, rs, 1.0)[:, None], 0.0)
    radial = np.abs((c * xhat).sum(-1))
    tangential = np.linalg.norm(c - (c * xhat).sum(-1, keepdims=True) * xhat, axis=-1)
    comp = np.abs(c).max(axis=-1)  # (T, P)
    gtt = np.abs(sf.G[..., 0, 0][:, inside])
    far = (rs >= far_range[0]) & (rs <= far_range[1])
    scale, far_scale = float(np.median(gtt)), float(np.median(gtt[:, far])) if far.any() else float("nan")
    far_abs = float(comp[:, far].max()) if far.any() else float("nan")
    return {"max_abs": float(comp.max()), "max_norm": float(np.linalg.norm(c, axis=-1).max()), "radial_max": float(radial.max()), "tangential_max": float(tangential.max()),
            "far_abs": far_abs, "far_radial": float(radial[:, far].max()) if far.any() else float("nan"),
            "far_tangential": float(tangential[:, far].max()) if far.any() else float("nan"),
            "max_relative": float(comp.max() / scale) if scale > 0 else None,
            "far_relative": far_abs / far_scale if far.any() and far_scale > 0 else None,
            "relative_to": "median |G_tt| over the same region", "far_range": list(far_range)}


def _rotations(dim: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """count random rotations of R^dim: (count, dim, dim)."""
    if dim == 2:
        a = rng.uniform(0, 2 * np.pi, count)
        return np.stack([np.stack([np.cos(a), -np.sin(a)], -1), np.stack([np.sin(a), np.cos(a)], -1)], -2)
    from scipy.stats import special_ortho_group  # scipy.stats loads where rotations are drawn

    return special_ortho_group.rvs(dim, size=count, random_state=rng).reshape(count, dim, dim)


def symmetry_check(sf: SampledField, live=None, samples: int = 2000, seed: int = 0,
                   centre: np.ndarray | None = None) -> dict | None:
    """Anisotropy under random spatial rotations about ``centre`` (default the origin); None for
    one spatial dimension."""
    d = sf.d
    if d < 3:
        return None
    rng = np.random.default_rng(seed)
    c = np.zeros(d - 1) if centre is None else np.asarray(centre, dtype=np.float64)
    h = sf.spatial_spacing
    rmax = float(min(min(c[k] - a[0], a[-1] - c[k]) for k, a in enumerate(sf.axes[1:])))
    rmin = 0.0 if live is not None else 2.0 * h
    v = rng.normal(size=(samples, d - 1))
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    rad = (rmin ** (d - 1) + rng.uniform(size=samples) * ((0.9 * rmax) ** (d - 1) - rmin ** (d - 1))) ** (1 / (d - 1))
    xs = v * rad[:, None]
    t = sf.times[rng.integers(0, len(sf.times), samples)]
    R = _rotations(d - 1, samples, rng)
    Rx = np.einsum("pij,pj->pi", R, xs) + c
    xs = xs + c
    X, RX = np.column_stack([t, xs]), np.column_stack([t, Rx])
    if live is not None:
        G1, G2 = live.metric(X), live.metric(RX)
        method = "direct"
    else:
        from scipy.interpolate import RegularGridInterpolator

        interp = RegularGridInterpolator(sf.axes, sf.G.reshape(sf.shape + (d * d,)), method="linear")
        G1, G2 = interp(X).reshape(-1, d, d), interp(RX).reshape(-1, d, d)
        method = "interpolation"
    Rh = np.zeros((samples, d, d))
    Rh[:, 0, 0] = 1.0
    Rh[:, 1:, 1:] = R
    diff = G2 - Rh @ G1 @ np.swapaxes(Rh, -1, -2)
    rel = np.linalg.norm(diff, axis=(-1, -2)) / np.linalg.norm(G1, axis=(-1, -2))
    return {"anisotropy": float(np.median(rel)), "anisotropy_p95": float(np.quantile(rel, 0.95)),
            "anisotropy_max": float(rel.max()), "samples": samples, "method": method,
            "r_range": [float(rmin), float(0.9 * rmax)], "centre": c,
            "measure": "median over points of |G(Rx) - R G(x) R^T|_F / |G(x)|_F"}
