#!/bin/bash
# Issue 15 (plan time), second stage of dev91_budget_run.sh, on the 91-query dev set (suite seed 1) with the pull-back hinge-tight checkpoints, seeds 0
# and 1, under the table row's planner (G², four batched starts, three-leg candidates, 63-node table; dev91_table_run.sh
# passed 177 of 182 query runs with it, refinement 479–507 ms of a 620–660 ms plan, two suites at a time): a smaller
# refinement budget.  The first stage's results (seg64 178, it5 177 of 182; it5 plan 408 against 645 ms) said the
# refinement's cost is in its number of field calls, not their size; so fewer calls: it3 (--plan iterations=3) and
# seg64_it5_lv2 (--plan segments=64 --plan iterations=5 --plan refine_levels=2: levels 32 and 64 only).
# Rule as in the first stage, over both stages' variants: the least median plan time among those whose passes (of
# 182) are within one of the base's 177 goes to the test suite.
# Each suite skipped if its suite.json exists.
cd "$(dirname "$0")/../.."
PY="${PYTHON:-python}"
run() {  # seed name options...
  local s=$1 name=$2
  shift 2
  [ -f runs/m6d_refine_dev91/s${s}_$name/suite.json ] && return 0
  "$PY" -m robotics suite6d runs/m6d_hinge_tight24_pullback/sweep/s$s/ckpt.pt --out runs/m6d_refine_dev91/s${s}_$name \
    --suite-seed 1 --threads 1 --no-figures --quiet "$@"
}
P="--plan via_refine=4 --plan refine_batched=true --plan via_legs=3 --plan metric_power=2 --plan table_nodes=63"
for v in "it3 --plan iterations=3" "seg64_it5_lv2 --plan segments=64 --plan iterations=5 --plan refine_levels=2"; do
  set -- $v
  name=$1; shift
  run 0 pullback_p2_table63_$name $P "$@" & run 1 pullback_p2_table63_$name $P "$@" & wait
done
