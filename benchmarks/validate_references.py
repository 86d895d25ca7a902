"""Every analytic reference through the validator at its default grid: expected and reported side by side.

    python benchmarks/validate_references.py [--out reports/validator/references.md]

For each family (its closed-form truth from ``truth(t)``): the expected verdict and horizons, the
verdict ``analysis.horizon`` reports, its horizon surfaces (kind, median/min/max radius about the
centre, method) on the slice t = 0, the largest pointwise error of each expected horizon in grid
spacings (over all slices), and the static limit.  Grids as the validator's defaults: 5 slices over
[−1, 1], 65² nodes in 3D, 33³ in 4D (one fewer where the metric is singular at r = 0).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from analysis.checks import symmetry_check  # noqa: E402
from analysis.references import parse_reference  # noqa: E402
from analysis.sampled import grid_axes, sample_reference  # noqa: E402
from analysis.validate import analyse_horizons  # noqa: E402
from analysis.verdicts import counted  # noqa: E402

FAMILIES = ["schwarzschild:M=0.15", "schwarzschild-pg:M=0.15", "schwarzschild-ks:M=0.15", "schwarzschild-isotropic:M=0.6",
            "reissner-nordstrom:M=0.4,Q=0.38", "reissner-nordstrom-ks:M=0.4,Q=0.38", "kerr-ks:M=0.25,a=0.1",
            "kerr-ks:M=0.25,a=0.3", "kerr:M=0.25,a=0.1", "btz:M=0.25,l=1", "btz-ef:M=0.25,l=1",
            "btz-rotating:M=0.5,J=0.4,l=1", "btz-charged:M=0.41,Q=0.68,l=1", "btz-charged-ef:M=0.41,Q=0.68,l=1",
            "de-sitter:l=0.8", "de-sitter-pg:l=0.8", "schwarzschild-de-sitter:M=0.1,l=0.9",
            "schwarzschild-de-sitter-ks:M=0.1,l=0.9", "vaidya:M0=0.15,M1=0.2", "vaidya-ks:M0=0.15,M1=0.2",
            "schwarzschild-boosted:M=0.15,v=0.3", "minkowski:n=4"]


def error_in_h(surfaces, truth, h):
    best = np.inf
    for s in counted(surfaces):
        if s["kind"] != truth["kind"]:
            continue
        u = s["_y"] - truth["centre"]
        r = np.linalg.norm(u, axis=-1)
        best = min(best, float(np.abs(r - truth["radius"](u / r[:, None])).max()) / h)
    return best


def row(name: str) -> str:
    ref = parse_reference(name)
    sf = sample_reference(ref, grid_axes(ref.dimension, include_origin=ref.regular_at_origin))
    t0 = time.perf_counter()
    hz = analyse_horizons(sf, ref.metric, known_stationary=not ref.time_dependent,
                          symmetry=lambda c: symmetry_check(sf, None, 500, 0, centre=c))
    seconds = time.perf_counter() - t0
    h = sf.spatial_spacing
    facts = ref.facts()
    exp = ", ".join(f"{x['kind']} {x['r_min']:.4g}–{x['r_max']:.4g}" for x in facts["horizons"]) or "—"
    k0 = int(np.argmin(np.abs(sf.times)))
    got = ", ".join(f"{s['kind']} {s['r_median']:.4g} [{s['r_min']:.4g}, {s['r_max']:.4g}]"
                    + ("" if s.get("resolved", True) else " (unresolved)") for s in hz["per_slice"][k0]["horizon_surfaces"]
                    if s["kind"] != "marginal") or "—"
    errs = []
    for t in facts["horizons"] and [x["kind"] for x in facts["horizons"]]:
        worst = max(error_in_h(p["horizon_surfaces"], next(x for x in ref.truth(p["t"])["horizons"] if x["kind"] == t), h)
                    for p in hz["per_slice"])
        errs.append(f"{t} {worst:.3f}" if np.isfinite(worst) else f"{t} not found")
    sl_exp = ", ".join(f"{x['r_min']:.4g}–{x['r_max']:.4g}" for x in facts["static_limit"]) or "—"
    sl_got = ", ".join(f"{x['r_median']:.4g} [{x['r_min']:.4g}, {x['r_max']:.4g}]"
                       for x in hz["per_slice"][k0]["static_limit_surfaces"]) or "—"
    ok = "✓" if hz["verdict"] == facts["verdict"] else "✗"
    return (f"| `{ref.name}` | {facts['verdict']} | {hz['verdict']} {ok} | {exp} | {got} | {'; '.join(errs) or '—'} | "
            f"{sl_exp} | {sl_got} | {h:.4f} | {seconds:.1f} |")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None)
    args = p.parse_args()
    lines = ["| reference | expected verdict | reported verdict | expected horizons (Euclidean r from the centre) | "
             "reported at t = 0: kind r_median [r_min, r_max] | worst pointwise error / h (all slices) | "
             "expected static limit | reported static limit | h | s |", "|" + "---|" * 10]
    for name in FAMILIES:
        lines.append(row(name))
        print(lines[-1], flush=True)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
