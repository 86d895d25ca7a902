"""The dev-set table of the refinement-budget variants (dev91_budget*_run.sh): passes of the 182 query runs
(seeds 0 and 1, suite seed 1) and the medians of the plan, refinement and candidate-pricing times.

    python reports/manipulator6d_refine/dev91_budget_table.py [RUNS_DIR]   (default runs/m6d_refine_dev91)
"""

from __future__ import annotations

import json
import statistics
import sys
from pathlib import Path

VARIANTS = [("", "full budget: 16…128 segments, 10 iterations a level"), ("_seg64", "--plan segments=64"),
            ("_it5", "--plan iterations=5"), ("_seg64_it5", "segments=64, iterations=5"),
            ("_it3", "--plan iterations=3"), ("_seg64_it5_lv2", "segments=64, iterations=5, refine_levels=2"),
            ("_seg64_it5_screen4", "segments=64, iterations=5, via_screen_pieces=4"),
            ("_seg64_it5_via256", "segments=64, iterations=5, via=256"), ("_seg32_it5", "segments=32, iterations=5")]


def main() -> int:
    root = Path(sys.argv[1] if len(sys.argv) > 1 else "runs/m6d_refine_dev91")
    print("| variant | passes of 182 | plan ms | refine ms | pricing ms | length / RRTConnect |")
    print("|---|---:|---:|---:|---:|---:|")
    for suffix, what in VARIANTS:
        files = [root / f"s{s}_pullback_p2_table63{suffix}" / "suite.json" for s in (0, 1)]
        if not all(f.exists() for f in files):
            print(f"| {what} | (not run) | | | | |")
            continue
        rows = [r for f in files for r in json.loads(f.read_text())["rows"]]
        med = lambda k: statistics.median(r[k] for r in rows)  # noqa: E731
        ratio = statistics.median(r["length_over_rrt"] for r in rows if r["length_over_rrt"])
        print(f"| {what} | {sum(r['pass'] for r in rows)} | {med('plan_ms'):.0f} | {med('refine_ms'):.0f} | "
              f"{med('field_ms'):.0f} | {ratio:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
