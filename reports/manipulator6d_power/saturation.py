#!/usr/bin/env python3
"""Does saturation of the learned metric mark the failing paths?  For every suite query, re-planned
with the suite's planner: the largest eigenvalue of G along the densified final path (every second
dense configuration) against the clamp's ceiling e^{2L}, and the share of those configurations within
10% of it.  If failing paths alone reached the ceiling, a planner could avoid saturated candidates
using the metric alone.

    python reports/manipulator6d_power/saturation.py CKPT SUITE_DIR/rows.jsonl
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))

from failures import replanned  # noqa: E402  (beside this script)
from robotics.manipulator6d.collision import densify  # noqa: E402


def main(ckpt: str, rows_path: str) -> None:
    shares = {True: [], False: []}
    ceiling = None
    for r, _, metric, plan in replanned(ckpt, rows_path, failing_only=False):
        if ceiling is None:
            from robotics.common.suite_report import load_regime_field

            ceiling = float(np.exp(2 * load_regime_field(ckpt, "manipulator6d")[0].cfg.clamp.L))
        with torch.no_grad():
            top = torch.linalg.eigvalsh(metric(densify(torch.from_numpy(plan.points))[::2]).double())[:, -1]
        share = float((top >= 0.9 * ceiling).double().mean())
        shares[bool(r["pass"])].append(share)
        print(f"{r['level']} {r['index']} {'PASS' if r['pass'] else 'FAIL'} max λ / ceiling {float(top.max()) / ceiling:.3f}"
              f" share ≥ 0.9 ceiling {share:.3f}", flush=True)
    for ok in (True, False):
        s = np.array(shares[ok])
        if s.size:
            print(f"{'passing' if ok else 'failing'} ({s.size}): share ≥ 0.9 ceiling {s.min():.3f}–{s.max():.3f}, "
                  f"median {np.median(s):.3f}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
