"""Two 6D planner configurations on the same suite queries, interleaved: pass rate and time.

    python benchmarks/bench_plan6d_configs.py CKPT SUITE_JSON [--a KEY=VALUE ...] [--b KEY=VALUE ...]
                                              [--limit N] [--threads 1]

SUITE_JSON is a ``suite6d`` run's ``suite.json``: its rows give every query's scene, start and goal
(the 91 certified queries), so no certification or RRTConnect runs here.  CKPT is a manipulator6d
checkpoint.  Each configuration is ``PlanConfig()`` with its KEY=VALUE overrides (``--a`` default:
refine=false, the planner without refinement; ``--b`` default: the same with via_screen_pieces=4).  The
two share the scene's encoding where they ask for the same one (``encoding.ENCODING_KEYS``): each scene's table is then built once and both plan on it;
otherwise each configuration encodes the scene its own way (timed apart, both).

Per query the scene is encoded once (timed apart, as the suite does), then both configurations plan
it, in alternating order (A first on even queries, B first on odd), each path checked by the suite's
dense test (joint steps ≤ 0.01 rad).  Printed: each configuration's pass count, median plan time
(field, search, refine and total, ms), the median over queries of B's time over A's (one run, the same
load), on how many queries both chose the same path, and, where the suite's rows hold RRTConnect's
length, the median of the planned joint length over it.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from lorentz.train.config import apply_overrides  # noqa: E402
from robotics.manipulator6d.collision import ArmCollision, joint_path_length  # noqa: E402
from robotics.manipulator6d.encoding import ENCODING_KEYS  # noqa: E402
from robotics.manipulator6d.plan import PlanConfig, plan_joint_path  # noqa: E402
from robotics.manipulator6d.reproduce import load_manipulator_field  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict  # noqa: E402
from robotics.manipulator6d.suite import Evaluator6D, SuiteOptions6D  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("ckpt")
    ap.add_argument("suite_json")
    ap.add_argument("--a", nargs="*", default=["refine=false"], help="configuration A's PlanConfig overrides")
    ap.add_argument("--b", nargs="*", default=["refine=false", "via_screen_pieces=4"],
                    help="configuration B's PlanConfig overrides")
    ap.add_argument("--limit", type=int, default=0, help="the first N queries only (0: all)")
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    field = load_manipulator_field(args.ckpt)[0].eval()
    rows = json.loads(Path(args.suite_json).read_text())["rows"]
    if args.limit:
        rows = rows[:args.limit]
    cfgs = {"A": apply_overrides(PlanConfig(), args.a), "B": apply_overrides(PlanConfig(), args.b)}
    shared = all(getattr(cfgs["A"], k) == getattr(cfgs["B"], k) for k in ENCODING_KEYS)
    out = {k: {"pass": [], "field": [], "search": [], "refine": [], "total": [], "points": [], "length": []}
           for k in cfgs}
    encode = []
    # the suite's scene encoding (a table if asked), one for both where they share it
    evaluators = {k: Evaluator6D(field, SuiteOptions6D(plan=cfgs["A" if shared else k])) for k in cfgs}
    for i, row in enumerate(rows):
        scene = scene_from_dict(row["scene"])
        checker = ArmCollision(scene)
        t0 = time.perf_counter()
        metrics = {"A": evaluators["A"].metric_of(scene)[0]}
        metrics["B"] = metrics["A"] if shared else evaluators["B"].metric_of(scene)[0]
        encode.append(time.perf_counter() - t0)
        start, goal = np.asarray(row["start"]), np.asarray(row["goal"])
        for key in ("AB" if i % 2 == 0 else "BA"):
            with torch.no_grad():
                plan = plan_joint_path(metrics[key], start, goal, cfgs[key])
            o = out[key]
            o["pass"].append(plan.points is not None and checker.dense_free(torch.from_numpy(plan.points)))
            for part in ("field", "search", "refine", "total"):
                o[part].append(plan.seconds[part])
            o["points"].append(plan.points)
            if plan.points is not None and row.get("rrt_length"):
                o["length"].append(joint_path_length(torch.from_numpy(plan.points)) / row["rrt_length"])
        print(f"[{i + 1}/{len(rows)}] {row['level']}#{row['index']} A {'pass' if out['A']['pass'][-1] else 'FAIL'} "
              f"{1e3 * out['A']['total'][-1]:.0f} ms, B {'pass' if out['B']['pass'][-1] else 'FAIL'} "
              f"{1e3 * out['B']['total'][-1]:.0f} ms", file=sys.stderr)
    n = len(rows)
    print(f"{n} queries of {args.suite_json}; checkpoint {args.ckpt}; scene encoding median "
          f"{1e3 * statistics.median(encode):.1f} ms (once per scene{'' if shared else ' and configuration'}, apart)")
    for key, sets in (("A", args.a), ("B", args.b)):
        o = out[key]
        times = ", ".join(f"{part} {1e3 * statistics.median(o[part]):.1f}" for part in ("field", "search", "refine"))
        print(f"{key} ({' '.join(sets) or 'defaults'}): pass {sum(o['pass'])}/{n} "
              f"({100 * sum(o['pass']) / n:.1f}%), plan ms median {1e3 * statistics.median(o['total']):.1f} ({times})"
              + (f", length / RRTConnect median {statistics.median(o['length']):.3f}" if o["length"] else ""))
    ratio = statistics.median(b / a for a, b in zip(out["A"]["total"], out["B"]["total"]))
    same = sum(a is not None and b is not None and a.shape == b.shape and np.array_equal(a, b)
               for a, b in zip(out["A"]["points"], out["B"]["points"]))
    print(f"B / A plan time, median over queries: {ratio:.3f}; the same path on {same} of {n} queries")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
