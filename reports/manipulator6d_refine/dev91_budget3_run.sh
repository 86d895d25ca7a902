#!/bin/bash
# Issue 15 (plan time), third stage of dev91_budget_run.sh, on the 91-query dev set (suite seed 1) with the pull-back hinge-tight checkpoints, seeds 0
# and 1, under the table row's planner (G², four batched starts, three-leg candidates, 63-node table; dev91_table_run.sh
# passed 177 of 182 query runs with it, refinement 479–507 ms of a 620–660 ms plan, two suites at a time): a smaller
# refinement budget.  After two stages (dev91_budget_run.sh, dev91_budget2_run.sh) the rule adopted seg64_it5
# (--plan segments=64 --plan iterations=5: 176 of 182, plan 272 against 645 ms, refinement 151 ms, candidate pricing
# 116 ms); it3 passed 176 in 307 ms, seg64_it5_lv2 175 (out).  The candidates' pricing is now the larger part, so:
# seg64_it5_screen4 (the same and --plan via_screen_pieces=4: every via candidate priced with 4 pieces a leg first,
# the 64 cheapest then with 8).  Rule: it replaces seg64_it5 on the test suite if its dev passes are within one of
# the base's 177 and its median plan time is lower.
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
for v in "seg64_it5_screen4 --plan segments=64 --plan iterations=5 --plan via_screen_pieces=4"; do
  set -- $v
  name=$1; shift
  run 0 pullback_p2_table63_$name $P "$@" & run 1 pullback_p2_table63_$name $P "$@" & wait
done
