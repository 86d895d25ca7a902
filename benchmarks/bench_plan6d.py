"""Time the 6D learned planner's initial-path searches against grid A* priced one node per call.

    python benchmarks/bench_plan6d.py CKPT [--queries 4] [--max-expansions 1000] [--batch 64]
                                           [--rule-edges 20000]

CKPT is a manipulator6d checkpoint.  Queries are drawn on the training scene T1 (free start
and goal whose straight joint path collides; the collision checker only draws them, the
planners never see it).  For every query, measured in the same run, without refinement:

* baseline: grid A* (9 nodes per axis, 'pairs', local heuristic w = 1.5) pricing one node's
  72 moves per field call (batch 1), at most ``--max-expansions`` expansions;
* A* batched: the same search with ``--batch`` nodes priced per call (same expansions: the
  prefetch is exact; the script checks that the two node paths agree);
* via: 512 via-point candidates priced in one call (the default search);
* lattice: G tabulated on the whole grid, node-averaged edge weights, scipy Dijkstra
  (``robotics.lattice``; always finishes, the exact shortest path of its graph).

Printed: per query the wall times, expansions and the initial path's metric length (midpoint
rule, the same pricing for every search), then the median ratio of each time to the
baseline, and field throughput (µs per metric point) at 72 and 8 208 points per call.
Then the two edge rules on ``--rule-edges`` random 'pairs' edges of the first query's grid:
|node-averaged − midpoint| / midpoint, median and 90th percentile.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from robotics.manipulator6d.collision import ArmCollision  # noqa: E402
from robotics.manipulator6d.paths import random_free  # noqa: E402
from robotics.manipulator6d.plan import PlanConfig, neighbour_offsets, plan_joint_path, query_grid  # noqa: E402
from robotics.manipulator6d.reproduce import load_manipulator_field  # noqa: E402
from robotics.manipulator6d.scene import scene_grid, t1  # noqa: E402


def queries(checker: ArmCollision, n: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        a, b = random_free(checker, rng, 1)[0], random_free(checker, rng, 1)[0]
        if not checker.dense_free(torch.from_numpy(np.stack([a, b]))):
            out.append((a, b))
    return out


def throughput(metric, n: int, repeats: int = 5) -> float:
    x = torch.rand(n, 6, dtype=torch.float64, generator=torch.Generator().manual_seed(0)) * 6.0 - 3.0
    metric(x)
    t = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        metric(x)
        t.append(time.perf_counter() - t0)
    return 1e6 * statistics.median(t) / n


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("ckpt")
    ap.add_argument("--queries", type=int, default=4)
    ap.add_argument("--max-expansions", type=int, default=1000)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--rule-edges", type=int, default=20000, help="edges for the rule comparison (0: skip)")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    try:
        field, cfg, _ = load_manipulator_field(args.ckpt)
    except Exception as e:  # one line, exit 2
        print(f"error: {e}", file=sys.stderr)
        return 2
    scene = t1()
    with torch.no_grad():
        fmap = field.encode(scene_grid(scene, cfg.field))
    metric = lambda x: field(x, fmap)  # noqa: E731
    base = PlanConfig(search="astar", refine=False, max_expansions=args.max_expansions, batch=1)
    confs = {"A* batch 1": base, f"A* batch {args.batch}": PlanConfig(search="astar", refine=False,
                                                                    max_expansions=args.max_expansions,
                                                                    batch=args.batch),
             "via 512": PlanConfig(search="via", refine=False),
             "lattice": PlanConfig(search="lattice", refine=False)}
    ratios: dict[str, list[float]] = {k: [] for k in confs}
    qs = queries(ArmCollision(scene), args.queries)
    for qi, (a, b) in enumerate(qs):
        times, plans = {}, {}
        for name, pc in confs.items():
            t0 = time.perf_counter()
            with torch.no_grad():
                plans[name] = plan_joint_path(metric, a, b, pc)
            times[name] = time.perf_counter() - t0
        p1, pk = plans["A* batch 1"], plans[f"A* batch {args.batch}"]
        same = (p1.astar_points is None and pk.astar_points is None) or (
            p1.astar_points is not None and pk.astar_points is not None
            and np.array_equal(p1.astar_points, pk.astar_points))
        parts = [f"{k} {1e3 * t:.0f} ms ({plans[k].expanded} exp, {plans[k].field_calls} A* field calls, "
                 f"length {plans[k].astar_cost:.4g})" for k, t in times.items()]
        print(f"query {qi}: " + ", ".join(parts) + f"; A* paths agree: {same}")
        for k in confs:
            ratios[k].append(times[k] / times["A* batch 1"])
    print("median time / A* batch 1: " + ", ".join(f"{k} {statistics.median(v):.3f}" for k, v in ratios.items()))
    with torch.no_grad():
        print(f"field: {throughput(metric, 72):.1f} µs/point at 72 points per call, "
              f"{throughput(metric, 513 * 16):.1f} µs/point at 8208")
    if args.rule_edges:
        err = rule_difference(metric, qs[0][0], args.rule_edges)
        print(f"edge rules on {args.rule_edges} pairs edges: |node-averaged - midpoint| / midpoint "
              f"median {np.median(err):.3f}, 90th percentile {np.quantile(err, 0.9):.3f}")
    return 0


def rule_difference(metric, start: np.ndarray, n: int, seed: int = 0) -> np.ndarray:
    """Relative difference of the node-averaged and the midpoint weight on n random edges."""
    grid = query_grid(start, 9)
    offs = neighbour_offsets("pairs")
    rng = np.random.default_rng(seed)
    shape = np.asarray(grid.shape)
    idx = rng.integers(0, shape, size=(4 * n, 6))
    tgt = idx + offs[rng.integers(0, len(offs), 4 * n)]
    ok = np.all((tgt >= 0) & (tgt < shape), axis=-1)
    p = np.asarray(grid.lo) + idx[ok][:n] * grid.spacing
    q = np.asarray(grid.lo) + tgt[ok][:n] * grid.spacing
    P, Q = torch.from_numpy(p), torch.from_numpy(q)
    d = Q - P
    with torch.no_grad():
        form = lambda x: torch.einsum("ei,eij,ej->e", d, metric(x).to(torch.float64), d)  # noqa: E731
        mid = form(0.5 * (P + Q)).sqrt()
        avg = (0.5 * (form(P) + form(Q))).sqrt()
    return ((avg - mid).abs() / mid).numpy()


if __name__ == "__main__":
    sys.exit(main())
