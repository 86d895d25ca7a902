#!/usr/bin/env python3
"""The 6D variants over five training seeds (issue 15), from their sweep directories.

    python reports/manipulator6d_seeds/summarise.py NAME=SWEEP_DIR [NAME=SWEEP_DIR ...] > OUT.md

Each SWEEP_DIR is a ``python -m lorentz sweep manipulator6d`` directory (its results.jsonl: one line per
training seed, each with the full suite on the 91 certified queries), or a directory of suites alone, one
SWEEP_DIR/s<seed>/suite/suite.json a training seed (``python -m robotics suite6d`` run again on a sweep's
checkpoints with other planner settings, e.g. ``reports/manipulator6d_refine/rows_run.sh``).  Prints, per variant, one row of
the all-levels figures — pass rate, strong separation, median separation, initial-path pass, learned /
RRTConnect length and the planner's median time per query (scene encoding apart) — as the mean over the
seeds with its 95% bootstrap interval of the mean (``lorentz.sweep.report.bootstrap_interval``, the
sweep report's), and each seed's pass rate; then each variant's per-level table as the reproduction
page shows it (``robotics.manipulator6d.paper.table``).  NAME=DIR1+DIR2 pools the seeds of several
directories into one variant (e.g. seeds 0-4 of one sweep and 5-9 of another).
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from lorentz.sweep.engine import read_results  # noqa: E402
from lorentz.sweep.reproduce.page import entry_text, seeds_text, summarise  # noqa: E402
from robotics.manipulator6d.paper import table  # noqa: E402

PLAN_MS = "plan ms (median, encoding apart)"
ROW = ("Pass rate (%)", "Strong sep (≥2×, %)", "Median sep (×)", "Initial path pass (%)",
       "Learned / RRTConnect length (median)", PLAN_MS)


def lines_of(directories: list[Path]) -> list[dict]:
    """The finished seeds of one variant, each with the directory ("dir") its suite lies in."""
    out = []
    for directory in directories:
        if not (directory / "results.jsonl").exists():  # suites alone: DIR/s<seed>/suite/suite.json
            lines = [{"tag": p.parent.parent.name, "seed": int(p.parent.parent.name[1:]), "status": "done",
                      "evaluation": {"suite": {"table": json.loads(p.read_text())["table"]}}}
                     for p in directory.glob("s[0-9]*/suite/suite.json")]
        else:
            lines = [ln for ln in read_results(directory) if ln.get("status") == "done"]
        out += [{**ln, "dir": directory} for ln in lines]
    return sorted(out, key=lambda ln: ln["seed"])


def all_levels(lines: list[dict], label: str) -> dict:
    """The All column's ``label`` per seed; the planning time (the sweep line keeps no timings of the
    suite) as each seed's median plan_ms over its queries, from DIR/<tag>/suite/suite.json where it exists."""
    if label == PLAN_MS:
        values = []
        for ln in lines:
            path = ln["dir"] / ln["tag"] / "suite" / "suite.json"
            if not path.exists():  # a sweep's results.jsonl copied without its suites: no timings
                continue
            rows = json.loads(path.read_text())["rows"]
            values.append(statistics.median(r["plan_ms"] for r in rows))
    else:
        values = [((ln["evaluation"]["suite"]["table"].get("All") or {}).get(label)) for ln in lines]
    return summarise({"values": [v for v in values if isinstance(v, (int, float))]})


def main(args: list[str]) -> int:
    if not args or any("=" not in a for a in args):
        print(__doc__, file=sys.stderr)
        return 2
    variants = [(a.split("=", 1)[0], a.split("=", 1)[1]) for a in args]
    head = ["variant", "seeds", *ROW, "pass per seed"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    detail = []
    for name, d in variants:
        lines = lines_of([Path(x) for x in d.split("+")])
        per_seed = ", ".join(f"s{ln['seed']} {ln['evaluation']['suite']['table']['All']['Pass rate (%)']:.1f}"
                             for ln in lines)
        out.append("| " + " | ".join([name, str(len(lines)), *(entry_text(all_levels(lines, r)) for r in ROW),
                                      per_seed]) + " |")
        cell = {"point": {}, "planned": [ln["seed"] for ln in lines], "lines": lines}
        (t,) = table([cell])
        rows = [f"| {r['label']} | {seeds_text(r) if 'planned' in r else ''} | "
                + " | ".join(entry_text(summarise(e)) for e in r["cells"]) + " |" for r in t["rows"]]
        detail += [f"\n### {name} (`{d}`)\n", "|  | seeds | " + " | ".join(t["columns"]) + " |",
                   "|" + "---|" * (len(t["columns"]) + 2), *rows]
    print("\n".join(out))
    print("\n".join(detail))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
