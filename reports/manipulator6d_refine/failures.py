#!/usr/bin/env python3
"""Whose failure is a failing suite query: the planner's search, or the learned metric's?

    python reports/manipulator6d_refine/failures.py CKPT SUITE_DIR [--plan KEY=VALUE ...] [--fine 2048]

SUITE_DIR: a ``python -m robotics suite6d`` output of the checkpoint CKPT (its ``rows.jsonl``, or the
``suite.json`` a sweep's suite leaves).  ``--plan``: the planner the suite ran (``PlanConfig`` overrides, the
scene's encoding included, e.g. ``table_nodes=63``); default the suite's default planner.  For every failing
query, RRTConnect's collision-free path (the suite's own baseline, ``rrt_baseline``) is refined under the
learned metric exactly as that planner refines its own candidates (``plan.refinements``: the same segments,
iterations, levels and preconditioning), and the planner's path is planned again (deterministic).  Both are
then priced alike, finely: resampled to ``--fine`` points at equal joint-space spacing and summed by the
midpoint rule, so that neither cost is the coarse price of a few long segments.  A free refined RRTConnect
path of lower metric length than the planner's colliding one means the metric prices a free way cheaper and
the search missed it (**search**); a refined RRTConnect path that collides, or a free one that costs more, means
the metric's cheap way through this query collides (**metric**).  The RRTConnect path is planned with the
collision checker, which the learned planner never sees: this is a diagnosis, not a planner.  Prints one
line per failing query and the count of each kind.

Why the fine price (2026-12-25): the suite's ``rrt_cost`` is the midpoint rule on the simplified path's own few
segments (5 on L3#1), which can sit far from the path's metric length: on L3#1 (the L = 5 row, seed 3) it gave 12.1
for a path that costs 29.6 cut into 2,048 pieces.  Suites run since then also carry ``rrt_fine_cost``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from lorentz.train.config import apply_overrides  # noqa: E402
from robotics.common.planning import polyline_cost, resample_polyline  # noqa: E402
from robotics.manipulator6d.collision import ArmCollision  # noqa: E402
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path, refinements  # noqa: E402
from robotics.manipulator6d.reproduce import load_manipulator_field  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict  # noqa: E402
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D, rrt_baseline  # noqa: E402


def suite_rows(suite_dir: str | Path) -> list[dict]:
    """The query rows of a suite directory: ``rows.jsonl`` if it has one, else ``suite.json``'s."""
    d = Path(suite_dir)
    if (d / "rows.jsonl").exists():
        return [json.loads(line) for line in (d / "rows.jsonl").read_text().splitlines() if line]
    return json.loads((d / "suite.json").read_text())["rows"]


def classify(field, rows: list[dict], cfg: PlanConfig, fine: int) -> list[dict]:
    ev = Evaluator6D(field, SuiteOptions6D(plan=cfg))
    out = []
    for r in rows:
        if r["pass"]:
            continue
        query = f"{r['level']}#{r['index']}"
        checker = ArmCollision(scene_from_dict(r["scene"]))
        metric, _ = ev.metric_of(checker.scene)
        start, goal = np.asarray(r["start"]), np.asarray(r["goal"])
        rrt = rrt_baseline(checker, r["seed"], start, goal)
        if not rrt.solved:
            out.append({"query": query, "kind": "no RRTConnect path"})
            continue
        with torch.no_grad():
            plan = plan_joint_path(metric, start, goal, cfg)
        ref = refinements(metric, [rrt.path], cfg, cfg.segments, cfg.refine_levels)[0]
        with torch.no_grad():
            priced = {k: polyline_cost(metric, resample_polyline(p, fine))
                      for k, p in (("learned", plan.points), ("rrt", rrt.path), ("refined_rrt", ref.points))}
        clearance = checker.min_clearance(torch.from_numpy(ref.points))
        search = clearance >= 0 and priced["refined_rrt"] < priced["learned"]
        out.append({"query": query, "learned_cost": priced["learned"], "learned_clearance": r["min_clearance"],
                    "rrt_cost": priced["rrt"], "refined_rrt_cost": priced["refined_rrt"],
                    "refined_rrt_clearance": clearance, "kind": "search" if search else "metric"})
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("ckpt")
    ap.add_argument("suite_dir")
    ap.add_argument("--plan", nargs="*", default=[], metavar="KEY=VALUE",
                    help="the suite's planner: PlanConfig overrides (default: the suite's default planner)")
    ap.add_argument("--fine", type=int, default=2048, help="points each path is resampled to for its price")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    field, _, _ = load_manipulator_field(args.ckpt)
    found = classify(field.eval(), suite_rows(args.suite_dir), apply_overrides(PlanConfig(), args.plan), args.fine)
    print(f"| query | planner: length / clearance | RRTConnect: length, refined / clearance (at {args.fine} points) "
          "| kind |")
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
