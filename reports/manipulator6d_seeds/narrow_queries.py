#!/usr/bin/env python3
"""Are the suite queries that fail at every seed the ones with no room for the training's clearance?

    python reports/manipulator6d_seeds/narrow_queries.py [--clearance 0.05] [--checks 250000] SUITE_JSON ...

SUITE_JSON: ``suite.json`` of suite runs on the same 91 certified queries (one per training seed).
For every query: how many of the runs fail it, the least clearance of its start and goal, and whether
RRTConnect finds a path for the arm with its moving links inflated by ``--clearance`` (the margin the
positives of ``paths.clearance`` keep) within ``--checks`` collision-checked configurations (the
suite's own certification budget), seeded as the suite seeds its RRTConnect.  A query whose ends sit
closer than the clearance, or whose every free path passes closer, has no path of the kind the metric
was trained to price cheaply.  Prints a table per query class (failing at every run, at some, at none).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from robotics.manipulator6d.collision import ArmCollision  # noqa: E402
from robotics.manipulator6d.ompl import RRTConnectPlanner  # noqa: E402
from robotics.manipulator6d.scene import scene_from_dict  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("suites", nargs="+")
    ap.add_argument("--clearance", type=float, default=0.05)
    ap.add_argument("--checks", type=int, default=250_000)
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    runs = [json.loads(Path(p).read_text())["rows"] for p in args.suites]
    keys = [(r["level"], r["index"]) for r in runs[0]]
    if any([(r["level"], r["index"]) for r in rows] != keys for rows in runs):
        raise SystemExit("the suite runs do not hold the same queries")
    out = []
    for k, row in enumerate(runs[0]):
        checker = ArmCollision(scene_from_dict(row["scene"]))
        start, goal = np.asarray(row["start"]), np.asarray(row["goal"])
        ends = float(checker.clearance(torch.from_numpy(np.stack([start, goal]))).min())
        wide = checker.inflated(args.clearance)
        solved = False
        if ends >= args.clearance:
            res = RRTConnectPlanner(wide, seed=(row["seed"] + 12345) % (2**31)).plan(
                start, goal, 60.0, simplify_seconds=0.0, max_checks=args.checks, simplify_checks=0)
            solved = res.solved
        fails = sum(not rows[k]["pass"] for rows in runs)
        out.append({"query": f"{row['level']}#{row['index']}", "fails": fails, "ends": ends, "wide": solved})
        print(f"[{k + 1}/{len(keys)}] {out[-1]}", file=sys.stderr)
    n = len(runs)
    print(f"{len(keys)} queries, {n} runs; clearance {args.clearance}, RRTConnect budget {args.checks} checks\n")
    print("| queries | count | ends closer than the clearance | no inflated RRTConnect path (ends clear) |")
    print("|---|---:|---:|---:|")
    for name, sel in ((f"fail at all {n} runs", lambda o: o["fails"] == n),
                      ("fail at some", lambda o: 0 < o["fails"] < n), ("pass at every run", lambda o: o["fails"] == 0)):
        group = [o for o in out if sel(o)]
        close = sum(o["ends"] < args.clearance for o in group)
        blocked = sum(o["ends"] >= args.clearance and not o["wide"] for o in group)
        print(f"| {name} | {len(group)} | {close} | {blocked} |")
    print("\n| query | runs failing | ends' clearance | inflated path found |")
    print("|---|---:|---:|---|")
    for o in sorted(out, key=lambda o: -o["fails"]):
        if o["fails"]:
            print(f"| {o['query']} | {o['fails']} | {o['ends']:.3f} | {'yes' if o['wide'] else 'no'} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
