#!/bin/bash
# Issue 15, on the 91-query dev set (suite seed 1) with the pull-back hinge-tight checkpoints, seeds 0 and 1
# (../manipulator6d_seeds/scenes24_hinge_tight_pullback_run.sh), under the row's planner (G², four batched starts,
# three-leg candidates): the field itself against its workspace metric tabulated once per scene
# (--plan table_nodes=N --plan table_spacing=0.05: N³ nodes over the voxel box, 0.05 m over the arm's reach;
# robotics.manipulator6d.pullback.PullbackField.tabulated).  Why: the field costs 1.8 s a query alone, and on the
# test suite's seed 0 the 63-node table planned in 0.8 s but passed 87 of 91 against 90.  N = 63 puts a node at
# every feature-grid node and midway (spacing 0.0242 m, half the 32³ grid's); N = 94 at every third (0.0161 m).
# Rule fixed before the run: the coarsest table whose passes (of 182) are within one of the field's is adopted for
# the test rows; if neither is, the 94-node table is run on the test suite anyway and the gap reported.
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
P="--plan via_refine=4 --plan refine_batched=true --plan via_legs=3 --plan metric_power=2"
run 0 pullback_p2 $P & run 1 pullback_p2 $P & wait
run 0 pullback_p2_table63 $P --plan table_nodes=63 & run 1 pullback_p2_table63 $P --plan table_nodes=63 & wait
run 0 pullback_p2_table94 $P --plan table_nodes=94 & run 1 pullback_p2_table94 $P --plan table_nodes=94 & wait
