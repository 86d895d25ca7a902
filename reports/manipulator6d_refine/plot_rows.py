#!/usr/bin/env python3
"""The 6D rows of issue 15 in one figure: pass rate (mean over training seeds, 95% bootstrap interval, each seed a
dot) against the planner's median time per query, with the targets (≥ 95% mean, ≤ 100 ms) drawn in.

    python reports/manipulator6d_refine/plot_rows.py [--out reports/manipulator6d_refine/rows.png]

Reads each row's suites (DIR/s<seed>/suite/suite.json, the directories of this page); a row's time is the median over its seeds of each seed's median plan_ms
(scene encoding apart), measured with two suites sharing the two cores; the rows marked "faster machine" ran on
one, some beside other jobs, and those marked "loaded" beside other jobs, so their times compare with no other row's."""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from lorentz.sweep.report import bootstrap_interval  # noqa: E402

HERE = Path(__file__).resolve().parent
ROWS = (  # (label, directory of per-seed suites)
    ("hinge-tight, four starts", HERE / "hinge_tight_k4"),
    ("hinge-tight, four starts + 3 legs", HERE / "hinge_tight_k4_legs3"),
    ("grazing, four starts + 3 legs", HERE / "graze_k4_legs3"),
    ("grazing, batched", HERE / "graze_k4_legs3_batched"),
    ("grazing, batched, G²", HERE / "graze_k4_legs3_batched_p2"),
    ("grazing, batched, seeds 5-9", HERE / "graze_more_k4_legs3_batched"),
    ("hinge-tight, batched, G²", HERE / "hinge_tight_k4_legs3_batched_p2"),
    ("hinge-tight, batched, G², seeds 5-9", HERE / "hinge_tight_more_k4_legs3_batched_p2"),
    ("hinge, batched, G²", HERE / "hinge_k4_legs3_batched_p2"),
    ("hinge-tight, one start, G²", HERE / "hinge_tight_p2"),
    ("hinge-tight, 48 scenes, batched, G² (faster machine)", HERE / "hinge_tight48_k4_legs3_batched_p2"),
    ("hinge-tight, 48³ voxels, batched, G² (faster machine, loaded)", HERE / "hinge_tight_voxels48_k4_legs3_batched_p2"),
    ("hinge-tight, pull-back, batched, G² (faster machine, loaded)", HERE / "hinge_tight_pullback_k4_legs3_batched_p2"),
    ("hinge-tight, pull-back, batched, G², seeds 5-9 (faster machine, loaded)",
     HERE / "hinge_tight_pullback_more_k4_legs3_batched_p2"),
    ("hinge-tight, pull-back on its 63-node table, batched, G² (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_p2_table63"),
    ("hinge-tight, pull-back on its 63-node table, batched, G (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_table63"),
    ("the same table, G², half the refinement budget (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_p2_table63_seg64_it5"),
    ("the same table, G, half the refinement budget (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5"),
    ("the same table, G², half the budget, δᵀG^pδ without G (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_p2_table63_seg64_it5_qf2"),
    ("the same table, G, half the budget, δᵀG^pδ without G (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_qf2"),
    ("the same, three refinement levels, G² (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_p2_table63_seg64_it5_l3"),
    ("the same, three refinement levels, G (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_l3"),
    ("the same, one preconditioned level, bounded pricing, G² (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_p2_table63_seg64_it5_pc"),
    ("the same, one preconditioned level, bounded pricing, G (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_pc"),
    ("the same, G, run again beside the next (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_pc_again"),
    ("the same, G, three iterations (faster machine)",
     HERE / "hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_pc_it3"),
    ("pull-back trained with grazing negatives, the G planner of one level (loaded)",
     HERE / "hinge_tight_pullback_graze_k4_legs3_batched_table63_seg64_it5_pc"),
    ("the same, fine selection at 1,024 points (loaded)",
     HERE / "hinge_tight_pullback_graze_k4_legs3_batched_table63_seg64_it5_pc_sel1024"),
    ("grazing + clamp bound 4, fine selection at 1,024 (3-5 processes on two cores)",
     HERE / "hinge_tight_pullback_graze_clamp4_k4_legs3_batched_table63_seg64_it5_pc_sel1024"),
    ("grazing + clamp bound 4, fine selection at 256, compiled form",
     HERE / "hinge_tight_pullback_graze_clamp4_k4_legs3_batched_table63_seg64_it5_pc_sel256_compiled"),
    ("the same, seeds 5-9 (beside a training and each other)",
     HERE / "hinge_tight_pullback_graze_clamp4_more_k4_legs3_batched_table63_seg64_it5_pc_sel256_compiled"),
)


def row_figures(directory: Path) -> tuple[list[float], float] | None:
    """(pass rate per seed (%), median plan ms) of a row, or None where its suites are not here."""
    suites = sorted(directory.glob("s[0-9]*/suite/suite.json"))
    if not suites:
        return None
    passes, times = [], []
    for path in suites:
        rows = json.loads(path.read_text())["rows"]
        passes.append(100.0 * sum(r["pass"] for r in rows) / len(rows))
        times.append(statistics.median(r["plan_ms"] for r in rows))
    return passes, statistics.median(times)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=str(HERE / "rows.png"))
    args = ap.parse_args(argv)
    fig, ax = plt.subplots(figsize=(11, max(5.0, 1.0 + 0.2 * len(ROWS))))  # tall enough for the legend
    for k, (label, directory) in enumerate(ROWS):
        got = row_figures(directory)
        if got is None:
            print(f"skipped (no suites): {directory}", file=sys.stderr)
            continue
        passes, ms = got
        mean = statistics.fmean(passes)
        lo, hi = bootstrap_interval(passes) or (mean, mean)
        colour, marker = plt.cm.tab20(k % 20), "os^D"[(k // 20) % 4]  # past 20 rows the colours repeat, the marker not
        ax.errorbar([ms], [mean], yerr=[[mean - lo], [hi - mean]], fmt=marker, color=colour, capsize=4, label=label)
        ax.scatter([ms] * len(passes), passes, s=10, color=colour, alpha=0.4)
    ax.axhline(95, color="k", ls="--", lw=0.8)
    ax.axhline(98, color="k", ls=":", lw=0.8)
    ax.axvline(100, color="k", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("learned planner, median ms a query (scene encoding apart; two suites on two cores)")
    ax.set_ylabel("pass rate (%), 91 queries")
    ax.set_title("6D suite: mean over seeds with 95% interval, seeds as dots\ntargets: ≥ 95% mean (dashed), ≥ 98% best seed (dotted), ≤ 100 ms (dashed)", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
