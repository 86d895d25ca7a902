#!/bin/bash
# Issue 15 (plan time): the budget with three coarse-to-fine levels (16, 32, 64 segments; --plan refine_levels=3),
# adopted on the dev set by the budget's rule (bench_levels_run.sh "" refine_levels=3 l4_vs_l3, 2026-12-25 02:21:
# 178 of 182 dev passes against 177, 0.90-0.91x the time interleaved; two levels, 175, were not), on the test suite
# (91 queries, five training seeds): the G table row first, then G².  Two suites at a time; each skipped if done.
set -e
cd "$(dirname "$0")/../.."
SRC=runs/m6d_hinge_tight24_pullback/sweep
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5 --plan refine_levels=3"
reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_l3 $P
reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_p2_table63_seg64_it5_l3 $P \
  --plan metric_power=2
