"""Planar planning times as ratios against baselines measured in the same run.

  python benchmarks/bench_planar2d.py CKPT [--scenes 10]

For each of the first L5 suite scenes (seeded as in the suite):
  learned   field encoding + edge costs of the 64² roadmap (16-connected) + our A*
  oracle    exact occupancy table + our A* (the baseline: it knows the obstacles)
  dijkstra  scipy's C Dijkstra on the same learned edge costs (how much the pure-Python A*
            costs against a compiled shortest-path search of the same graph)
Prints medians and the ratios learned/oracle and A*/dijkstra (same machine, same run).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch
from scipy.sparse.csgraph import dijkstra

from robotics.planar2d.paths import csgraph, metric_costs, occupancy_costs, plan_baseline, plan_on_costs
from robotics.planar2d.raster import scene_tensor
from robotics.planar2d.reproduce import load_planar_field
from robotics.planar2d.suite import Evaluator2D, LEVELS, SuiteOptions


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("ckpt")
    p.add_argument("--scenes", type=int, default=10)
    args = p.parse_args()
    torch.set_num_threads(1)
    field, cfg, _ = load_planar_field(args.ckpt)
    ev = Evaluator2D(field, SuiteOptions(), cfg.pools.clearance)
    rm = ev.rm
    t = {"learned": [], "oracle": [], "astar": [], "dijkstra": []}
    for i in range(args.scenes):
        case = ev.case(LEVELS[4], i)
        with torch.no_grad():
            t0 = time.perf_counter()
            fmap = field.encode(scene_tensor(case.scene))
            costs = metric_costs(lambda x: field(x, fmap), rm)
            t1 = time.perf_counter()
        pts, res = plan_on_costs(rm, costs, case.start, case.goal)
        t2 = time.perf_counter()
        occ = occupancy_costs(case.scene, rm, 0.0)
        plan_baseline(rm, occ, case.start, case.goal)
        t3 = time.perf_counter()
        g = csgraph(rm, costs)
        s, e = int(rm.grid.nearest(case.start)), int(rm.grid.nearest(case.goal))
        t4 = time.perf_counter()
        d = dijkstra(g, indices=s)[e]
        t5 = time.perf_counter()
        assert abs(d - res.cost) <= 1e-9 * max(1.0, d), (d, res.cost)  # same graph, same shortest cost
        t["learned"].append(t2 - t0)
        t["oracle"].append(t3 - t2)
        t["astar"].append(t2 - t1)
        t["dijkstra"].append(t5 - t4)
    med = {k: float(np.median(v)) for k, v in t.items()}
    for k, v in med.items():
        print(f"{k:<10} {1e3 * v:8.1f} ms (median of {args.scenes})")
    print(f"learned / oracle      {med['learned'] / med['oracle']:.2f}×")
    print(f"our A* / scipy Dijkstra {med['astar'] / med['dijkstra']:.2f}×")


if __name__ == "__main__":
    main()
