#!/usr/bin/env python3
"""Are the suite queries that fail at every seed the ones with no room for the training's clearance?

    python reports/manipulator6d_seeds/narrow_queries.py [--clearance 0.05] [--checks 250000] [--queries SUITE_JSON]
                                                         SUITE_JSON|RESULTS_JSONL ...

SUITE_JSON: ``suite.json`` of suite runs on the same 91 certified queries (one per training seed), or a
sweep's ``results.jsonl`` (every run in it).
For every query: how many of the runs fail it, whether its start and goal keep the clearance (the least
clearance of the arm with its moving links inflated by it is ≥ 0 there), and whether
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
from robotics.manipulator6d.suite import baseline_seed  # noqa: E402


def suite_rows(path: str) -> list[list[dict]]:
    """The rows of a suite run (``suite.json``), or of every run of a sweep (``results.jsonl``: each
    line's evaluation.suite.rows)."""
    text = Path(path).read_text()
    if path.endswith(".jsonl"):
        return [json.loads(line)["evaluation"]["suite"]["rows"] for line in text.splitlines() if line.strip()]
    return [json.loads(text)["rows"]]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("suites", nargs="+")
    ap.add_argument("--clearance", type=float, default=0.05)
    ap.add_argument("--checks", type=int, default=250_000)
    ap.add_argument("--queries", help="a suite.json whose rows give the scenes, starts and goals (for runs whose "
                                      "rows lack them, as a sweep's results.jsonl does); default: the first run's")
    args = ap.parse_args(argv)
    torch.set_num_threads(1)
    runs = [rows for p in args.suites for rows in suite_rows(p)]
    keys = [(r["level"], r["index"]) for r in runs[0]]
    geometry = suite_rows(args.queries)[0] if args.queries else runs[0]
    def same(r, g):  # the same query: level and index, and the case seed where the row keeps it
        return (r["level"], r["index"]) == (g["level"], g["index"]) and r.get("seed", g["seed"]) == g["seed"]

    if any(len(rows) != len(geometry) or not all(map(same, rows, geometry)) for rows in runs):
        raise SystemExit("the suite runs do not hold the same queries")
    out = []
    for k, row in enumerate(geometry):
        checker = ArmCollision(scene_from_dict(row["scene"]))
        start, goal = np.asarray(row["start"]), np.asarray(row["goal"])
        wide = checker.inflated(args.clearance)
        # the least clearance of the ends for the inflated arm: ≥ 0 iff the moving links keep the
        # clearance there (the base is not inflated)
        ends = float(wide.clearance(torch.from_numpy(np.stack([start, goal]))).min())
        solved = False
        if ends >= 0:
            res = RRTConnectPlanner(wide, seed=baseline_seed(row["seed"])).plan(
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
        close = sum(o["ends"] < 0 for o in group)
        blocked = sum(o["ends"] >= 0 and not o["wide"] for o in group)
        print(f"| {name} | {len(group)} | {close} | {blocked} |")
    print("\n| queries | count | failing query runs | share |")
    print("|---|---:|---:|---:|")
    for name, sel in (("a path keeps the clearance", lambda o: o["wide"]),
                      ("no path keeps it (ends too close, or none found)", lambda o: not o["wide"])):
        group = [o for o in out if sel(o)]
        bad = sum(o["fails"] for o in group)
        print(f"| {name} | {len(group)} | {bad} of {n * len(group)} | {100 * bad / max(1, n * len(group)):.1f}% |")
    print("\n| query | runs failing | ends' clearance, inflated arm | inflated path found |")
    print("|---|---:|---:|---|")
    for o in sorted(out, key=lambda o: -o["fails"]):
        if o["fails"]:
            print(f"| {o['query']} | {o['fails']} | {o['ends']:.3f} | {'yes' if o['wide'] else 'no'} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
