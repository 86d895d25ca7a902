#!/bin/bash
# Issue 15, on the 91-query dev set (suite seed 1) with the hinge-tight checkpoints, seeds 0 and 1, as dev91_run.sh
# ran them (K = 4, with and without three-leg candidates); each suite skipped if its suite.json exists.
#   dev91_batched_run.sh [batched|power|power15|p2_iter20]
# batched: the four refined starts in one batched L-BFGS (--plan refine_batched=true, robotics.common.lbfgs)
#   against one after the other.  Why: a field call on 128 points costs mostly fixed overhead (12.7 ms with
#   gradient, 22.7 ms for 512), so four starts in one call should take about half the time; the line search
#   differs (backtracking Armijo, each path its own step), so the passes may differ too.
# power: the same batched, with three-leg candidates, planned under G² (--plan metric_power=2: the learned
#   log-spectrum doubled, so the ratio of the cost per radian near an obstacle to that in free space is squared),
#   against the batched k4_legs3 (174 of 182).  Why: most remaining failures graze a sphere by 0-10 mm; the learned
#   geodesics hug the obstacles, and a steeper price near them should move the cheapest path off the surface.
#   One value (p = 2), fixed before the run.
# power15: the same under G^1.5 (--plan metric_power=1.5, lorentz.geometry.spd_power), against p = 2 (181 of
#   182) and p = 1 (174).  Why: G²'s test-suite paths are 1.104× RRTConnect's length (target 1.1×); a power
#   between may keep most of the clearance at less length.  One value (the midpoint), fixed before the run.
# p2_iter20: G² with twice the L-BFGS iterations per refinement level (--plan iterations=20), against p = 2 with 10.
#   Why: whether G²'s longer paths (1.108× on this set) are partly unfinished refinements.  One value, fixed before.
cd "$(dirname "$0")/../.."
PY="${PYTHON:-python}"
run() {  # seed name options...
  local s=$1 name=$2
  shift 2
  [ -f runs/m6d_refine_dev91/s${s}_$name/suite.json ] && return 0
  "$PY" -m robotics suite6d runs/m6d_hinge_tight24/sweep/s$s/ckpt.pt --out runs/m6d_refine_dev91/s${s}_$name \
    --suite-seed 1 --threads 1 --no-figures --quiet "$@"
}
B="--plan via_refine=4 --plan refine_batched=true"
L="--plan via_legs=3"
case "${1:-batched}" in
  batched)
    run 0 k4_batched $B & run 1 k4_batched $B & wait
    run 0 k4_legs3_batched $B $L & run 1 k4_legs3_batched $B $L & wait ;;
  power)
    run 0 k4_legs3_batched_p2 $B $L --plan metric_power=2 & run 1 k4_legs3_batched_p2 $B $L --plan metric_power=2 & wait ;;
  p2_iter20)
    P="--plan metric_power=2 --plan iterations=20"
    run 0 k4_legs3_batched_p2_iter20 $B $L $P & run 1 k4_legs3_batched_p2_iter20 $B $L $P & wait ;;
  power15)
    P="--plan metric_power=1.5"
    run 0 k4_legs3_batched_p15 $B $L $P & run 1 k4_legs3_batched_p15 $B $L $P & wait ;;
esac
