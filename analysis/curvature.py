"""The field's own curvature scalars by finite differences on the sampled grid.

On one time slice t_k, with ∂ and ∂∂ of g_bc from second-order central differences
(``np.gradient``, one-sided of second order at the box edges; time derivatives from the
neighbouring slices, zero when the grid has one slice):

    Γ_{c,ab} = ½(∂_a g_bc + ∂_b g_ac − ∂_c g_ab),   Γ^e_ab = g^{ec} Γ_{c,ab}
    R_abcd  = ½(∂_b∂_c g_ad + ∂_a∂_d g_bc − ∂_a∂_c g_bd − ∂_b∂_d g_ac)
              + Γ_{f,bc} Γ^f_ad − Γ_{f,bd} Γ^f_ac
    R = g^{ac} g^{bd} R_abcd,    K = R_abcd R^abcd.

This is the convention under which the sympy derivation in ``references`` gives BTZ
R = −6/ℓ²; the tests hold the two implementations against each other.  Second derivatives
amplify grid noise σ by 1/h²: σ is estimated from fourth differences (``noise_level``) and the
invariants are flagged unreliable when σ/h² exceeds a tenth of the curvature scale.
"""

from __future__ import annotations

import numpy as np

from analysis.profiles import RadialBins
from analysis.sampled import SampledField
from analysis.slicing import inverse


def _spacing(coords: np.ndarray):
    """np.gradient's spacing for an axis: the step when it is uniform (faster path), else the coordinates."""
    step = np.diff(coords)
    return float(step[0]) if np.allclose(step, step[0], rtol=1e-9, atol=0) else coords


def _grad(a: np.ndarray, coords: np.ndarray, axis: int, rows: slice = slice(None)) -> np.ndarray:
    """∂a/∂x along ``axis`` of ``a``, which holds the nodes ``coords[rows]`` along it (uniformity
    and edge order decided on the whole axis: a block of it gets the whole axis's values)."""
    if len(coords) == 1:
        return np.zeros_like(a)
    spacing = _spacing(coords)
    if not isinstance(spacing, float):
        spacing = coords[rows]
    return np.gradient(a, spacing, axis=axis, edge_order=2 if len(coords) >= 3 else 1)


def first_derivatives(sf: SampledField, k: int, block: int = 8) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(g: (N..., d, d), ∂g: (d, N..., d, d) with [a, ..., b, c] = ∂_a g_bc, ∂_t∂_t g: (N..., d, d))
    on slice k.  The time derivatives (over a window of up to five slices) are taken ``block`` nodes
    of the first spatial axis at a time (they act node by node), so no window-sized temporary is held."""
    d, T = sf.d, len(sf.times)
    lo, hi = max(0, k - 2), min(T, k + 3)
    win, tw, kk = sf.G[lo:hi], sf.times[lo:hi], k - lo  # (W, N_1, …, d, d)
    g = win[kk]
    dg = np.empty((d,) + g.shape)
    dtt = np.empty(g.shape)
    for s in range(0, g.shape[0], block):
        gt_win = _grad(win[:, s:s + block], tw, 0)
        dg[0, s:s + block] = gt_win[kk]
        dtt[s:s + block] = _grad(gt_win, tw, 0)[kk]
    for i in range(1, d):
        dg[i] = _grad(g, sf.axes[i], i - 1)
    return g, dg, dtt


def _row_blocks(n: int, block: int) -> list[slice]:
    """Blocks of ``block`` (≥ 2) nodes covering 0 … n − 1; a one-node remainder joins the last block."""
    block = max(2, int(block))
    starts = list(range(0, n, block))
    if len(starts) > 1 and n - starts[-1] < 2:
        starts.pop()
    return [slice(s, e) for s, e in zip(starts, starts[1:] + [n])]


def second_derivatives(sf: SampledField, dg: np.ndarray, dtt: np.ndarray, rows: slice = slice(None)) -> np.ndarray:
    """∂∂g: (d, d, n, N_2..., d, d), [a, e, ..., b, c] = ∂_a ∂_e g_bc, on the n nodes ``rows`` of the
    first spatial axis, from ``first_derivatives`` (∂_a ∂_e = ∂_e ∂_a: each pair is taken once).
    Derivatives along that axis are taken over the block and one node either side of it, so every
    value is the one of the whole slice."""
    d = sf.d
    n1 = dg.shape[1]
    r0, r1, _ = rows.indices(n1)
    e0, e1 = max(0, r0 - 1), min(n1, r1 + 1)  # the block with its halo
    inner = slice(r0 - e0, r1 - e0)

    def along_x1(a):
        return _grad(a[e0:e1], sf.axes[1], 0, slice(e0, e1))[inner]

    ddg = np.empty((d, d, r1 - r0) + dg.shape[2:])
    ddg[0, 0] = dtt[r0:r1]
    ddg[0, 1] = ddg[1, 0] = along_x1(dg[0])
    ddg[1, 1] = along_x1(dg[1])
    for i in range(2, d):
        ddg[0, i] = ddg[i, 0] = _grad(dg[0, r0:r1], sf.axes[i], i - 1)
    for i in range(1, d):
        for j in range(max(i, 2), d):
            ddg[i, j] = ddg[j, i] = _grad(dg[i, r0:r1], sf.axes[j], j - 1)
    return ddg


def slice_derivatives(sf: SampledField, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Metric and derivatives on slice k, derivative indices first (contiguous blocks):
    g: (N..., d, d);  ∂g: (d, N..., d, d), [a, ..., b, c] = ∂_a g_bc;
    ∂∂g: (d, d, N..., d, d), [a, e, ..., b, c] = ∂_a ∂_e g_bc.
    ∂∂g alone is d² slices of G; ``slice_curvature`` holds it a block of rows at a time."""
    g, dg, dtt = first_derivatives(sf, k)
    return g, dg, second_derivatives(sf, dg, dtt)


def slice_curvature(sf: SampledField, k: int, block: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """(R, K): (N...) on slice k, the values of ``curvature_scalars(*slice_derivatives(sf, k))``, with
    ∂∂g built ``block`` nodes of the first spatial axis at a time."""
    g, dg, dtt = first_derivatives(sf, k, block)
    R, K = np.empty(g.shape[:-2]), np.empty(g.shape[:-2])
    for b in _row_blocks(g.shape[0], block):
        R[b], K[b] = curvature_scalars(g[b], dg[:, b], second_derivatives(sf, dg, dtt, b))
    return R, K


def curvature_scalars(g: np.ndarray, dg: np.ndarray, ddg: np.ndarray, chunk: int = 1024) -> tuple[np.ndarray, np.ndarray]:
    """(R, K): (...) from g (..., d, d), ∂g (d, ..., d, d), ∂∂g (d, d, ..., d, d) (layout of
    ``slice_derivatives``).

    Contractions are batched matrix products: with P = g⁻¹ ⊗ g⁻¹ acting on index pairs and
    R_abcd read as a (d², d²) matrix M[(ab), (cd)], R^abcd = P M P and K = Σ M ∘ (P M P).
    Nodes are processed ``chunk`` at a time so the d⁴ temporaries stay in cache."""
    lead, d = g.shape[:-2], g.shape[-1]
    N = int(np.prod(lead))
    g, dg, ddg = g.reshape(N, d, d), dg.reshape(d, N, d, d), ddg.reshape(d, d, N, d, d)
    R, K = np.empty(N), np.empty(N)
    for s in range(0, N, chunk):
        e = min(N, s + chunk)
        R[s:e], K[s:e] = _scalars(g[s:e], np.moveaxis(dg[:, s:e], 0, 1), np.moveaxis(ddg[:, :, s:e], (0, 1), (1, 2)))
    return R.reshape(lead), K.reshape(lead)


def _scalars(g: np.ndarray, dg: np.ndarray, ddg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    N, d = g.shape[0], g.shape[-1]
    gi = inverse(g)
    gl = 0.5 * (dg.transpose(0, 3, 1, 2) + dg.transpose(0, 3, 2, 1) - dg)  # Γ_{c,ab}: [N, c, a, b]
    gu = (gi @ gl.reshape(N, d, d * d)).reshape(N, d, d, d)  # Γ^e_ab
    second = 0.5 * (ddg.transpose(0, 3, 1, 2, 4) + ddg.transpose(0, 1, 3, 4, 2)
                    - ddg.transpose(0, 1, 3, 2, 4) - ddg.transpose(0, 3, 1, 4, 2))
    # quad1[a, b, c, d] = Σ_f Γ_{f,bc} Γ^f_ad;  the second quadratic term is quad1 with c ↔ d
    q = (np.swapaxes(gu.reshape(N, d, d * d), 1, 2) @ gl.reshape(N, d, d * d)).reshape(N, d, d, d, d)  # [a, d, b, c]
    quad1 = q.transpose(0, 1, 3, 4, 2)
    Rl = second + quad1 - np.swapaxes(quad1, -1, -2)  # R_abcd
    ric = (Rl.transpose(0, 2, 4, 1, 3).reshape(N, d * d, d * d) @ gi.reshape(N, d * d, 1)).reshape(N, d, d)
    R = (gi * ric).sum(axis=(-1, -2))
    P = (gi[:, :, None, :, None] * gi[:, None, :, None, :]).reshape(N, d * d, d * d)
    M = Rl.reshape(N, d * d, d * d)
    K = (M * (P @ M @ P)).sum(axis=(-1, -2))
    return R, K


NOISE_SHARE = 0.1


def noise_level(G: np.ndarray) -> float:
    """σ of white noise on G (one slice, (N…, d, d)): the fourth difference along each spatial axis
    annihilates cubics, and of white noise has variance 70σ²; the median absolute value over
    components and axes, /0.6745 for a Gaussian, /√70."""
    D = G.ndim - 2
    vals = []
    for ax in range(D):
        a = np.moveaxis(G, ax, 0)
        if a.shape[0] < 5:
            continue
        d4 = a[4:] - 4 * a[3:-1] + 6 * a[2:-2] - 4 * a[1:-3] + a[:-4]
        vals.append(np.median(np.abs(d4)))
    return float(np.median(vals) / 0.6745 / np.sqrt(70.0)) if vals else 0.0


def field_invariants(sf: SampledField, bins: RadialBins, t: float = 0.0) -> dict:
    """Ricci and Kretschmann scalars on the slice nearest t, with their radial medians."""
    k = int(np.argmin(np.abs(sf.times - t)))
    with np.errstate(all="ignore"):
        R, K = slice_curvature(sf, k)
    sigma = noise_level(sf.G[k])
    amplified = sigma / sf.spatial_spacing**2
    scale = max(float(np.nanmedian(np.abs(R[bins.labels >= 0]))), float(np.sqrt(np.nanmedian(np.abs(K[bins.labels >= 0])))),
                1e-300)
    flag = None
    if amplified > NOISE_SHARE * scale:
        flag = (f"curvature from a noisy field: the grid noise σ = {sigma:.3g} amplified by 1/h² ({amplified:.3g}) exceeds "
                f"{NOISE_SHARE:g} of the curvature scale ({scale:.3g}); the invariants are not reliable")
    return {"t": float(sf.times[k]), "r": bins.r, "ricci": bins.median(R), "kretschmann": bins.median(K),
            "noise_sigma": sigma, "noise_amplified": amplified, "noise_flag": flag, "reliable": flag is None,
            "ricci_median": float(np.median(R[bins.labels >= 0])),
            "kretschmann_median": float(np.median(K[bins.labels >= 0])),
            "method": "finite differences on the grid (2nd order)",
            "time_derivatives": "from neighbouring slices" if len(sf.times) > 1 else "assumed zero (one slice)",
            "_R": R, "_K": K}
