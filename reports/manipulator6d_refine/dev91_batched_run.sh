#!/bin/bash
# Issue 15, plan time: the four refined starts in one batched L-BFGS (--plan refine_batched=true,
# robotics.common.lbfgs) against one after the other, on the 91-query dev set (suite seed 1) with the
# hinge-tight checkpoints, seeds 0 and 1, as dev91_run.sh ran them (K = 4, with and without three-leg
# candidates).  Why: a field call on 128 points costs mostly fixed overhead (12.7 ms with gradient, 22.7 ms
# for 512), so four starts in one call should take about half the time; the line search differs
# (backtracking Armijo, each path its own step), so the passes may differ too.
cd "$(dirname "$0")/../.."
PY="${PYTHON:-python}"
run() {  # seed name options...
  local s=$1 name=$2
  shift 2
  [ -f runs/m6d_refine_dev91/s${s}_$name/suite.json ] && return 0
  "$PY" -m robotics suite6d runs/m6d_hinge_tight24/sweep/s$s/ckpt.pt --out runs/m6d_refine_dev91/s${s}_$name \
    --suite-seed 1 --threads 1 --no-figures --quiet "$@"
}
B="--plan refine_batched=true"
run 0 k4_batched --plan via_refine=4 $B & run 1 k4_batched --plan via_refine=4 $B & wait
run 0 k4_legs3_batched --plan via_refine=4 --plan via_legs=3 $B & run 1 k4_legs3_batched --plan via_refine=4 --plan via_legs=3 $B & wait
