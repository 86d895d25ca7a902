"""How much of the validator's reading of a learned field survives a perturbation at rounding level.

For each checkpoint the validator runs twice, at its defaults: on the field as it is, and on the field
with every entry of G multiplied by (1 + ε·ξ_ij(x)), ξ a fixed smooth pattern in [−1, 1] (symmetric in
i, j, a function of the point, so the perturbed field is still a field) and ε = 1e-12 by default: far
below anything the validator's tolerances resolve (its radii are quoted to 1e-3 of the box).  It
prints, per checkpoint, whether the field verdict, the genuine-horizon flag, the per-slice verdicts and
the horizon lists agree, and the largest change of a horizon radius; ``--json`` writes them.

    python benchmarks/validator_stability.py CKPT [CKPT …] [--eps 1e-12] [--json OUT.json]

A reading that changes under ε = 1e-12 is decided by rounding, not by the field.
"""

from __future__ import annotations

import argparse
import json
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def pattern(x: np.ndarray, d: int) -> np.ndarray:
    """ξ: (P, d, d) symmetric, entries sin(3 + 7i + 11j + (1 + i + j)·Σ_k x_k·(k + 1)) ∈ [−1, 1]."""
    i, j = np.meshgrid(np.arange(d), np.arange(d), indexing="ij")
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    s = (x * (np.arange(d) + 1.0)).sum(-1)  # (P,)
    return np.sin(3.0 + 7.0 * lo + 11.0 * hi + (1.0 + lo + hi) * s[:, None, None])


@contextmanager
def perturbed(eps: float):
    """Within it, every LiveField evaluation returns G·(1 + ε·ξ(x))."""
    from analysis.sampled import LiveField

    original = LiveField.evaluate

    def evaluate(self, x):
        G, mu, L = original(self, x)
        x = np.asarray(x, dtype=np.float64).reshape(-1, self.d)
        return G * (1.0 + eps * pattern(x, self.d)), mu, L

    LiveField.evaluate = evaluate
    try:
        yield
    finally:
        LiveField.evaluate = original


def reading(res: dict) -> dict:
    return {"verdict": res["verdict"], "genuine": res["genuine_horizon"],
            "per_slice": [p["verdict"] for p in res["per_slice"]],
            "horizons": [p["horizons"] for p in res["per_slice"]] + [res["horizons"]]}


def compare(a: dict, b: dict) -> dict:
    same_lists = all(len(x) == len(y) for x, y in zip(a["horizons"], b["horizons"]))
    dr = max((abs(u - v) for x, y in zip(a["horizons"], b["horizons"]) if len(x) == len(y) for u, v in zip(x, y)),
             default=0.0)
    return {"verdict": a["verdict"] == b["verdict"], "genuine": a["genuine"] == b["genuine"],
            "per_slice": a["per_slice"] == b["per_slice"], "horizon_lists": same_lists, "max_radius_change": dr}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ckpts", nargs="+", help="checkpoints of Lorentzian fields (ckpt.pt)")
    ap.add_argument("--eps", type=float, default=1e-12, help="relative size of the perturbation of G")
    ap.add_argument("--json", default=None, help="write the readings and comparisons here")
    args = ap.parse_args()
    import torch

    torch.set_num_threads(1)
    from analysis.horizon import analyse_field

    rows = []
    print(f"{'checkpoint':64s} {'verdict':22s} same: verdict genuine slices lists  max |Δr|")
    for ck in args.ckpts:
        base = reading(analyse_field(ck)[0])
        with perturbed(args.eps):
            pert = reading(analyse_field(ck)[0])
        c = compare(base, pert)
        rows.append({"checkpoint": ck, "eps": args.eps, "base": base, "perturbed": pert, "same": c})
        yn = {True: "yes", False: "NO"}
        print(f"{ck[-64:]:64s} {base['verdict']:22s} {yn[c['verdict']]:>7s} {yn[c['genuine']]:>7s} "
              f"{yn[c['per_slice']]:>6s} {yn[c['horizon_lists']]:>5s}  {c['max_radius_change']:.1e}", flush=True)
    n = len(rows)
    for key in ("verdict", "genuine", "per_slice", "horizon_lists"):
        print(f"{key}: the same in {sum(r['same'][key] for r in rows)} of {n}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
