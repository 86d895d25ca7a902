#!/bin/bash
# Issue 15: the pull-back hinge-tight checkpoints (../manipulator6d_seeds/scenes24_hinge_tight_pullback_run.sh, seeds
# 0-4) planned on their workspace metric tabulated once per scene (--plan table_nodes=63: 63³ nodes over the voxel
# box, a node at every feature-grid node and midway; 0.05 m over the arm's reach), adopted on the dev set
# (dev91_table_run.sh: 177 of 182 query runs, the same queries as the field itself, in 0.25x its plan time).
#   table_run.sh [p2|p1]
# p2: the row's planner (G², four batched starts, three-leg candidates) on the table.  Why: the field itself plans
#   in 1.8 s a query alone; the table moves its cost to the scene's encoding.
# p1: the same planner under G itself (no --plan metric_power).  Why: under G² the pull-back's paths are 1.28x
#   RRTConnect's length (target 1.1x); one start under G gave 1.055x at 93.2%, and four batched starts with
#   three-leg candidates have not been run under G with this readout.
# Values fixed before the runs; each seed's suite skipped if its suite.json exists.
set -e
cd "$(dirname "$0")/../.."
SRC=runs/m6d_hinge_tight24_pullback/sweep
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63"
case "${1:-p2}" in
  p2) reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_p2_table63 $P \
        --plan metric_power=2 ;;
  p1) reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_table63 $P ;;
esac
