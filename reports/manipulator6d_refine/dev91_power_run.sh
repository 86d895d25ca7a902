#!/bin/bash
# Issue 15: plan under G² (--plan metric_power=2: the learned log-spectrum doubled, so the ratio of the cost
# per radian near an obstacle to that in free space is squared) with four batched starts and three-leg
# candidates, on the 91-query dev set (suite seed 1), hinge-tight checkpoints seeds 0 and 1, against
# dev91_batched_run.sh's k4_legs3_batched (174 of 182).  Why: most remaining failures graze a sphere by
# 0-10 mm; the learned geodesics hug the obstacles, and a steeper price near them should move the cheapest
# path off the surface.  One value (p = 2), fixed before the run.
cd "$(dirname "$0")/../.."
PY="${PYTHON:-python}"
run() {  # seed name options...
  local s=$1 name=$2
  shift 2
  [ -f runs/m6d_refine_dev91/s${s}_$name/suite.json ] && return 0
  "$PY" -m robotics suite6d runs/m6d_hinge_tight24/sweep/s$s/ckpt.pt --out runs/m6d_refine_dev91/s${s}_$name \
    --suite-seed 1 --threads 1 --no-figures --quiet "$@"
}
O="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan metric_power=2"
run 0 k4_legs3_batched_p2 $O & run 1 k4_legs3_batched_p2 $O & wait
