"""python -m analysis.crossings CKPT [--json OUT]: the cross terms at every G_tt = 0 crossing of a
learned field, beside the lower bounds the theorems put on them (``analysis.theorems``).

Where G_tt = 0, det G = −bᵀ adj(S) b (b = G_ti, S the spatial block), so

    |b| ≥ bound = sqrt(|det G| / (|det S| ‖S⁻¹‖₂)),   |det G| = exp(2 tr H̃) = exp(2 Σ μ),

and also |b| = |G e_0| ≥ σ_min(G) ≥ exp(2 min μ).  A continuous field with b ≡ 0 cannot change the
sign of G_tt.  The ratio |b|/bound is ≥ 1 by the theorem: a check of the numerics.

Method, per time slice t_k (``--slices``, over the box as the validator takes them): the centre is the
validator's (``analysis.structure.structure_centre`` on G_tt sampled on the validator's default grid);
G_tt is evaluated on the live field along ``--rays`` directions from it (``analysis.surfaces.directions``)
at ``--steps`` radii up to the largest ball about the centre inside the box; every sign change between
neighbouring samples is refined by bisection on the live field (60 halvings: to float64 resolution in
r), and at the root G, μ (eigenvalues of H̃) and L (clamp scale) are evaluated.

JSON ("lorentz-crossings/1"): {schema, source, clamp {..., r_limit: the radius beyond which L(r) ≤ asinh 1
and no crossing can lie}, options, slices [{t, centre, centre_method, crossings, summary}], summary}.
A summary: {count, b_min, b_median, b_max, b_radial_share_median (|b·n̂|/|b|, n̂ the ray), ratio_min, ratio_median,
ratio_sigma_min (|b|/σ_min(G)), det_G_min, det_G_median, identity_error_max (the cofactor expansion against
det G, relative to Hadamard's bound), g_tt_residual_max (|G_tt|/max|G| at the refined roots), mu_spread_min
(max μ − min μ, ≥ ln(3+2√2) by the theorem), L_min (≥ asinh 1), r_min, r_max (about the centre), r_origin_max
(about the origin, where the clamp is centred: ≤ clamp.r_limit)}.
``--crossings`` keeps every crossing in the JSON ({r, x, b, b_norm, b_radial, det_G, det_S, inv_S_norm, bound,
ratio, sigma_min, mu, L, g}); otherwise each slice keeps only the crossing of least |b| and of least ratio.

Exit status: 0 done; 2 with one line on stderr for unusable input (missing, damaged or non-Lorentzian
checkpoint, bad option, unwritable output).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from analysis.theorems import MIN_CLAMP, MIN_SPREAD, clamp_radius, crossing_terms

SCHEMA = "lorentz-crossings/1"
DEFAULTS = dict(slices=5, rays=None, steps=400, resolution=None)
BISECTIONS = 60


def ray_roots(g_tt_at, centre: np.ndarray, dirs: np.ndarray, radii: np.ndarray,
              iterations: int = BISECTIONS) -> tuple[np.ndarray, np.ndarray]:
    """(ray index (C,), r (C,)) of every sign change of G_tt along the rays centre + r·dirs.

    g_tt_at: spatial points (P, D) → G_tt (P,); centre (D,), dirs (R, D) unit vectors, radii (M,)
    ascending.  A sign change is a strict one between neighbouring samples (a zero sample counts with
    the sign of neither side, so a root exactly on a sample is kept once); each is refined by
    bisection of its bracket, all brackets at once."""
    R, M = len(dirs), len(radii)
    f = g_tt_at((centre[None, None] + radii[None, :, None] * dirs[:, None]).reshape(-1, len(centre))).reshape(R, M)
    s = np.sign(f)
    ray, lo_idx = [], []
    for k in range(R):
        nz = np.flatnonzero(s[k])
        change = nz[:-1][s[k, nz[:-1]] != s[k, nz[1:]]]
        nxt = nz[1:][s[k, nz[:-1]] != s[k, nz[1:]]]
        ray += [k] * len(change)
        lo_idx += list(zip(change, nxt))
    if not ray:
        return np.zeros(0, dtype=int), np.zeros(0)
    ray = np.asarray(ray)
    lo = radii[[a for a, _ in lo_idx]].astype(np.float64)
    hi = radii[[b for _, b in lo_idx]].astype(np.float64)
    f_lo = f[ray, [a for a, _ in lo_idx]]
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        fm = g_tt_at(centre[None] + mid[:, None] * dirs[ray])
        same = np.sign(fm) == np.sign(f_lo)
        lo, f_lo = np.where(same, mid, lo), np.where(same, fm, f_lo)
        hi = np.where(same, hi, mid)
    return ray, 0.5 * (lo + hi)


def _summary(terms: dict, radial: np.ndarray, L: np.ndarray, r: np.ndarray, r_origin: np.ndarray) -> dict:
    n = len(r)
    if n == 0:
        return {"count": 0}
    b = terms["b_norm"]
    med = lambda v: float(np.median(v))
    out = {"count": n, "b_min": float(b.min()), "b_median": med(b), "b_max": float(b.max()),
           "b_radial_share_median": med(np.abs(radial) / b), "ratio_min": float(terms["ratio"].min()),
           "ratio_median": med(terms["ratio"]), "ratio_sigma_min": float(terms["ratio_sigma"].min()),
           "det_G_min": float(terms["det_G"].min()), "det_G_median": med(terms["det_G"]),
           "identity_error_max": float(terms["identity_error"].max()),
           "g_tt_residual_max": float(terms["g_relative"].max()),
           "L_min": float(L.min()) if L is not None else None, "r_min": float(r.min()), "r_max": float(r.max()),
           "r_origin_max": float(r_origin.max())}
    if "mu_spread" in terms:
        out["mu_spread_min"] = float(terms["mu_spread"].min())
    return out


def _record(terms: dict, k: int, r: np.ndarray, x: np.ndarray, radial: np.ndarray, mu, L) -> dict:
    return {"r": float(r[k]), "r_origin": float(np.linalg.norm(x[k, 1:])), "x": x[k].tolist(), "g": float(terms["g"][k]), "b": terms["b"][k].tolist(),
            "b_norm": float(terms["b_norm"][k]), "b_radial": float(radial[k]), "det_G": float(terms["det_G"][k]),
            "det_S": float(terms["det_S"][k]), "inv_S_norm": float(terms["inv_S_norm"][k]),
            "bound": float(terms["bound"][k]), "ratio": float(terms["ratio"][k]),
            "sigma_min": float(terms["sigma_min"][k]), "mu": None if mu is None else mu[k].tolist(),
            "L": None if L is None else float(L[k])}


def slice_crossings(evaluate, t: float, centre: np.ndarray, dirs: np.ndarray, radii: np.ndarray,
                    keep_all: bool = False) -> dict:
    """The G_tt = 0 crossings of one slice t along rays from the spatial ``centre`` (D,).

    evaluate: points (P, n) → (G (P, n, n), μ (P, n) or None, L (P,) or None), n = D + 1, time first.
    Returns {t, crossings: [record] (all, or the least-|b| and least-ratio ones), summary}."""
    D = len(centre)

    def at(xs: np.ndarray) -> np.ndarray:
        return np.concatenate([np.full((len(xs), 1), t), xs], -1)

    ray, r = ray_roots(lambda xs: evaluate(at(xs))[0][:, 0, 0], centre, dirs, radii)
    if len(r) == 0:
        return {"t": float(t), "crossings": [], "summary": {"count": 0}}
    xs = centre[None] + r[:, None] * dirs[ray]
    G, mu, L = evaluate(at(xs))
    terms = crossing_terms(G, mu)
    radial = np.einsum("pi,pi->p", terms["b"], dirs[ray][:, :D])
    keep = range(len(r)) if keep_all else sorted({int(np.argmin(terms["b_norm"])), int(np.argmin(terms["ratio"]))})
    return {"t": float(t), "crossings": [_record(terms, k, r, at(xs), radial, mu, L) for k in keep],
            "summary": _summary(terms, radial, L, r, np.linalg.norm(xs, axis=-1)), "_terms": terms, "_radial": radial,
            "_L": L, "_r": r, "_r_origin": np.linalg.norm(xs, axis=-1)}


def analyse_checkpoint(path, slices: int = 5, rays: int | None = None, steps: int = 400,
                       resolution: int | None = None, keep_all: bool = False) -> dict:
    """The crossings JSON (module docstring) of the checkpoint at ``path``, read with the validator's
    loader (``analysis.sampled.LiveField``)."""
    from analysis.sampled import LiveField, grid_axes, grid_points
    from analysis.structure import ball_radius, structure_centre
    from analysis.surfaces import directions
    from lorentz.train.config import to_dict

    live = LiveField(path)
    d = live.d
    axes = grid_axes(d, live.box, resolution, slices)
    space = axes[1:]
    dirs = directions(d - 1, rays or (64 if d == 3 else 200))
    out_slices, all_terms = [], []
    for t in axes[0]:
        grid = grid_points((np.array([t]),) + space).reshape(-1, d)
        g_tt = live.evaluate(grid)[0][:, 0, 0].reshape(tuple(len(a) for a in space))
        centre, how = structure_centre(g_tt, space)
        rmax = ball_radius(space, centre)
        radii = np.linspace(0.0, rmax * (1 - 1e-9), steps)
        sl = slice_crossings(live.evaluate, float(t), centre, dirs, radii, keep_all)
        sl.update(centre=centre.tolist(), centre_method=how)
        if "_terms" in sl:
            all_terms.append(tuple(sl.pop(k) for k in ("_terms", "_radial", "_L", "_r", "_r_origin")))
        out_slices.append(sl)
    if all_terms:
        terms = {k: np.concatenate([a[0][k] for a in all_terms]) for k in all_terms[0][0]}
        total = _summary(terms, *(np.concatenate([a[i] for a in all_terms]) for i in (1, 2, 3, 4)))
    else:
        total = {"count": 0}
    clamp = live.cfg.field.clamp
    return {"schema": SCHEMA, "source": {"path": str(path), "regime": live.data["regime"], "epoch": int(live.data["epoch"]),
                                         "frozen_axes": list(live.cfg.field.frozen_axes)},
            "clamp": {**to_dict(clamp), "L_center": clamp.center_scale(), "r_limit": clamp_radius(clamp),
                      "L_limit": MIN_CLAMP, "min_spread": MIN_SPREAD},
            "options": {"slices": slices, "rays": len(dirs), "steps": steps, "bisections": BISECTIONS},
            "slices": out_slices, "summary": total}


def main(argv: list[str] | None = None) -> int:
    """The command: one line ``error: …`` and exit 2 for any bad input (``lorentz.cli.guarded``)."""
    from lorentz.cli import guarded

    return guarded(_main)(argv)


def _main(argv: list[str] | None) -> int:
    import torch

    from lorentz.cli import Parser
    from lorentz.train.files import require_writable, to_jsonable, write_text_atomic

    p = Parser(prog="python -m analysis.crossings", description="Cross terms G_ti at every G_tt = 0 crossing of a "
               "checkpoint's field, against the bound |b| ≥ sqrt(|det G|/(|det S| ‖S⁻¹‖)).")
    p.add_argument("checkpoint", help="a lorentz checkpoint (ckpt.pt) of a Lorentzian field")
    p.add_argument("--json", dest="json_out", default=None, metavar="OUT", help="write the JSON result ('-': stdout)")
    p.add_argument("--slices", type=int, default=DEFAULTS["slices"], help="time slices over the box (default 5)")
    p.add_argument("--rays", type=int, default=None, help="rays from the centre (default 64 in 3D, 200 in 4D)")
    p.add_argument("--steps", type=int, default=DEFAULTS["steps"], help="samples along a ray before bisection (default 400)")
    p.add_argument("--crossings", action="store_true", help="keep every crossing in the JSON")
    args = p.parse_args(argv)
    torch.set_num_threads(1)
    if args.slices < 1 or args.steps < 2 or (args.rays is not None and args.rays < 1):
        raise ValueError("--slices and --rays must be at least 1, --steps at least 2")
    if args.json_out not in (None, "-"):
        require_writable(args.json_out, "--json")
    with np.errstate(all="ignore"):
        res = to_jsonable(analyse_checkpoint(args.checkpoint, args.slices, args.rays, args.steps,
                                             keep_all=args.crossings))
    text = json.dumps(res, indent=1, allow_nan=False)
    if args.json_out == "-":
        print(text)
        return 0
    if args.json_out is not None:
        write_text_atomic(Path(args.json_out), text + "\n")
    for line in summary_lines(res):
        print(line)
    return 0


def summary_lines(res: dict) -> list[str]:
    """A few lines: per slice, the number of crossings, min and median |b|, and the min ratio."""
    f = lambda v: "—" if v is None else f"{v:.3g}"
    lines = [f"{res['source']['path']}: {res['summary']['count']} G_tt = 0 crossings "
             f"(no crossing can lie beyond r = {f(res['clamp']['r_limit'])}, where L(r) ≤ asinh 1)"]
    for s in res["slices"] + [{"t": None, "summary": res["summary"]}]:
        m = s["summary"]
        head = "all" if s["t"] is None else f"t = {s['t']:+.2f}"
        if not m["count"]:
            lines.append(f"  {head}: no crossing")
            continue
        lines.append(f"  {head}: {m['count']} crossings at r ∈ [{m['r_min']:.3f}, {m['r_max']:.3f}]; |b| min "
                     f"{f(m['b_min'])}, median {f(m['b_median'])}; |b|/bound min {f(m['ratio_min'])}; "
                     f"|b|/σ_min(G) min {f(m['ratio_sigma_min'])}")
    return lines


if __name__ == "__main__":
    sys.exit(main())
