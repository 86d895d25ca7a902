#!/usr/bin/env python3
"""The learned planner's failing paths priced again, finely.

    python reports/manipulator6d_pricing/repriced.py CKPT SUITE_DIR/rows.jsonl

For every failing query (re-planned by ``reports/manipulator6d_power/failures.py``'s ``replanned``): the
initial path's cost as the search priced it (the midpoint rule on its 16 segments) and at 2,048 points,
whether it is free, the final (refined) path's cost as priced (128 segments) and at 2,048 points, and
RRTConnect's cost from the suite row (the midpoint rule on its simplified path's segments).
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "reports" / "manipulator6d_power"))

from failures import replanned  # noqa: E402
from robotics.common.planning import polyline_cost, resample_polyline  # noqa: E402


def main(ckpt: str, rows_path: str) -> None:
    for r, ch, metric, plan in replanned(ckpt, rows_path):
        init, fin = torch.from_numpy(plan.astar_points), torch.from_numpy(plan.points)

        def fine(p):
            return polyline_cost(metric, resample_polyline(p, 2048).numpy())

        print(r["level"], r["index"], f"initial: priced {plan.astar_cost:.1f}, at 2048 pts {fine(init):.1f}, "
              f"free {ch.dense_free(init)};", f"final: {plan.cost:.1f}, at 2048 pts {fine(fin):.1f}; "
              f"rrt_cost(suite) {r['rrt_cost']:.1f}; refined {plan.refined}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
