#!/bin/bash
# Issue 15: a five-seed row's checkpoints planned under G² (--plan metric_power=2) with four batched starts and
# three-leg candidates.  Chosen on the dev set (dev91_batched_run.sh power: 181 of 182 query runs against 174 under
# G, the value p = 2 fixed before that run and never varied); the test suite had not seen it.
#   power_run.sh graze         the grazing row's checkpoints (run first)
#   power_run.sh hinge_tight   the hinge-tight row's, the checkpoints the dev set measured it with (run second,
#                              after the grazing row gained nothing: seeds 86, 87, 88, 88 of 91 against 87, 88, 86, 89)
#   power_run.sh hinge         the hinge row's (no tight positives): does G² carry to another training?
#   power_run.sh one_start     the hinge-tight checkpoints under G² with the default planner (one start, two legs):
#                              how much of the gain is G²'s alone; exploratory (the dev set never saw this planner)
cd "$(dirname "$0")/../.."
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan metric_power=2"
case "$1" in
  graze) SRC=runs/m6d_graze24/sweep OUT=runs/m6d_refine/graze_k4_legs3_batched_p2 ;;
  hinge_tight) SRC=runs/m6d_hinge_tight24/sweep OUT=runs/m6d_refine/hinge_tight_k4_legs3_batched_p2 ;;
  hinge) SRC=runs/m6d_hinge24/sweep OUT=runs/m6d_refine/hinge_k4_legs3_batched_p2 ;;
  one_start) SRC=runs/m6d_hinge_tight24/sweep OUT=runs/m6d_refine/hinge_tight_p2 P="--plan metric_power=2" ;;
  *) echo "usage: $0 graze|hinge_tight|hinge|one_start" >&2; exit 2 ;;
esac
reports/manipulator6d_refine/rows_run.sh "$SRC" "$OUT" $P
