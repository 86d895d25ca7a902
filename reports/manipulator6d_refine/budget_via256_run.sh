#!/bin/bash
# Issue 15 (plan time): the table rows with the budget of budget_run.sh and half the via candidates (--plan via=256),
# on the test suite, five training seeds.  Why: stage 4 of dev91_budget_run.sh compared suites run one after another
# on a drifting host and kept seg64_it5; interleaved in one process on the dev queries
# (benchmarks/bench_plan6d_configs.py, seed 1 checkpoint) via=256 planned in 0.787x seg64_it5's time with 88 against
# 86 of 91 passing (its dev suites: 177 of 182, within the rule's one of 177), so by the rule's own criterion, timed
# fairly, it is the adopted budget.
# Result (budget.md): p1 95.6% in 302 ms against seg64_it5's 96.3% in 292 ms; seg64_it5 stays, p2 stopped unfinished.
#   budget_via256_run.sh [p1|p2]   p1: under G (the length row), p2: under G²
# Each seed's suite skipped if its suite.json exists.
set -e
cd "$(dirname "$0")/../.."
SRC=runs/m6d_hinge_tight24_pullback/sweep
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5 --plan via=256"
case "${1:-p1}" in
  p1) reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_via256 $P ;;
  p2) reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_p2_table63_seg64_it5_via256 $P \
        --plan metric_power=2 ;;
  *) echo "usage: $0 [p1|p2]" >&2; exit 2 ;;
esac
