#!/bin/bash
# Issue 15 (plan time): the table row under G itself (table_run.sh p1: 96.5% at 1.07x RRTConnect's length, 681 ms)
# with the refinement budget the dev set adopted for the G² row (dev91_budget*_run.sh: --plan segments=64
# --plan iterations=5), on the test suite, five training seeds.  Applied as adopted, not chosen again under G.
# Each seed's suite skipped if its suite.json exists.  (Run after budget_run.sh seg64_it5, as one command line.)
set -e
cd "$(dirname "$0")/../.."
SRC=runs/m6d_hinge_tight24_pullback/sweep
reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5 \
  --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5
