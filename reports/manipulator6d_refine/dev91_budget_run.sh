#!/bin/bash
# Issue 15 (plan time), on the 91-query dev set (suite seed 1) with the pull-back hinge-tight checkpoints, seeds 0
# and 1, under the table row's planner (G², four batched starts, three-leg candidates, 63-node table; dev91_table_run.sh
# passed 177 of 182 query runs with it, refinement 479–507 ms of a 620–660 ms plan, two suites at a time): a smaller
# refinement budget.  Variants: seg64 (--plan segments=64: levels 8…64 instead of 16…128), it5 (--plan iterations=5:
# five L-BFGS iterations a level instead of ten), seg64_it5 (both).
# Rule fixed before the runs: the variant with the least median plan time whose passes (of 182) are within one of
# the base's 177 is run on the test suite (budget_run.sh); if none is, none is, and the dev figures are reported.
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
for v in "seg64 --plan segments=64" "it5 --plan iterations=5" "seg64_it5 --plan segments=64 --plan iterations=5"; do
  set -- $v
  name=$1; shift
  run 0 pullback_p2_table63_$name $P "$@" & run 1 pullback_p2_table63_$name $P "$@" & wait
done
