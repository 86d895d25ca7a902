"""The paper's 6D row over training seeds on the same reproducible pools and the 91 suite queries:
mean, 95% bootstrap interval (10,000 resamples of the seeds, percentile) and range of each figure.

    python reports/manipulator6d_work/seeds.py [--planner TEXT] runs/m6d_work/arm/suite runs/m6d_work/arm_s1/suite … > seeds.md
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
from scipy.stats import bootstrap

FIGURES = (("pass (%)", "Pass rate (%)"), ("initial path pass (%)", "Initial path pass (%)"),
           ("median separation (×)", "Median sep (×)"), ("strong separation (%)", "Strong sep (≥2×, %)"),
           ("time per query (ms, median)", "Learned: total ms (median, encoding apart)"),
           ("length / RRTConnect (median)", "Learned / RRTConnect length (median)"))


def main(dirs: list[str], planner: str = "its default planner (via + refinement)") -> None:
    tables = [json.loads((Path(d) / "suite.json").read_text())["table"]["All"] for d in dirs]
    seeds = [json.loads((Path(d).parent / "config.json").read_text())["train"]["seed"] for d in dirs]
    print(f"Training seeds {', '.join(map(str, seeds))} ({len(dirs)} runs), all on the pools of runs/m6d_work/arm/pools;"
          f" the suite's 91 certified queries with {planner}.\n")
    print("| figure | mean | 95% bootstrap interval | min – max | per seed |")
    print("|---|---:|---:|---:|---|")
    for label, key in FIGURES:
        v = np.array([t[key] for t in tables], dtype=float)
        ci = bootstrap((v,), np.mean, n_resamples=10_000, method="percentile", random_state=0).confidence_interval
        print(f"| {label} | {v.mean():.3g} | {ci.low:.3g} – {ci.high:.3g} | {v.min():.3g} – {v.max():.3g} | "
              f"{', '.join(f'{x:.3g}' for x in v)} |")
    print("\nWith five seeds the percentile interval is rough (it cannot be wider than the range of the seeds).")


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--planner"]:
        main(args[2:], args[1])
    else:
        main(args)
