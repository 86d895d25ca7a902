#!/usr/bin/env python3
"""Whose failure is a failing suite query: the planner's search, or the learned metric's?

    python reports/manipulator6d_refine/failures.py [--segments 128] [--iterations 10] CKPT SUITE_DIR

SUITE_DIR: a ``python -m robotics suite6d`` output (its ``rows.jsonl``) of the checkpoint CKPT.  For every
failing query, RRTConnect's collision-free path (the suite's own baseline, ``rrt_baseline``) is refined under the learned metric exactly as the planner refines its own
candidates (``refine_geodesic``: the same segments and iterations), and its metric length and least
clearance are set beside the planner's final path.  A free path of lower metric length than the
planner's colliding one means the metric prices a free way cheaper and the search missed it (**search**);
a refined RRTConnect path that collides, or a free one that costs more, means the metric's cheap way
through this query collides (**metric**).  Priced with the planner's midpoint rule; the RRTConnect path
is planned with the collision checker, which the learned planner never sees: this is a diagnosis, not a
planner.  Prints one line per failing query and the count of each kind.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from robotics.common.planning import polyline_cost, refine_geodesic  # noqa: E402
from robotics.manipulator6d.collision import ArmCollision  # noqa: E402
from robotics.manipulator6d.plan import LIMIT  # noqa: E402
from robotics.manipulator6d.reproduce import load_manipulator_field  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict  # noqa: E402
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D, rrt_baseline  # noqa: E402


def classify(field, rows: list[dict], segments: int, iterations: int) -> list[dict]:
    ev = Evaluator6D(field, SuiteOptions6D())
    out = []
    for r in rows:
        if r["pass"]:
            continue
        checker = ArmCollision(scene_from_dict(r["scene"]))
        metric, _ = ev.metric_of(checker.scene)
        rrt = rrt_baseline(checker, r["seed"], np.asarray(r["start"]), np.asarray(r["goal"]))
        if not rrt.solved:
            out.append({"query": f"{r['level']}#{r['index']}", "kind": "no RRTConnect path"})
            continue
        with torch.no_grad():
            raw = polyline_cost(metric, rrt.path)
        with torch.enable_grad():
            ref = refine_geodesic(metric, rrt.path, -LIMIT, LIMIT, segments=segments, iterations=iterations)
        clearance = checker.min_clearance(torch.from_numpy(ref.points))
        search = clearance >= 0 and ref.cost < r["learned_cost"]
        out.append({"query": f"{r['level']}#{r['index']}", "learned_cost": r["learned_cost"],
                    "learned_clearance": r["min_clearance"], "rrt_cost": raw, "refined_rrt_cost": ref.cost,
                    "refined_rrt_clearance": clearance, "kind": "search" if search else "metric"})
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("ckpt")
    ap.add_argument("suite_dir")
    ap.add_argument("--segments", type=int, default=128, help="refinement segments (the planner's default)")
    ap.add_argument("--iterations", type=int, default=10, help="L-BFGS iterations a level (the planner's default)")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    field, _, _ = load_manipulator_field(args.ckpt)
    rows = [json.loads(line) for line in Path(args.suite_dir, "rows.jsonl").read_text().splitlines() if line]
    found = classify(field, rows, args.segments, args.iterations)
    print("| query | planner: length / clearance | RRTConnect: length, refined / clearance | kind |")
    print("|---|---|---|---|")
    for f in found:
        if "rrt_cost" not in f:
            print(f"| {f['query']} | | | {f['kind']} |")
            continue
        print(f"| {f['query']} | {f['learned_cost']:.2f} / {f['learned_clearance']:.3f} | {f['rrt_cost']:.2f}, "
              f"{f['refined_rrt_cost']:.2f} / {f['refined_rrt_clearance']:.3f} | {f['kind']} |")
    kinds = [f["kind"] for f in found]
    print(f"\n{len(found)} failing: " + ", ".join(f"{kinds.count(k)} {k}" for k in sorted(set(kinds))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
