#!/bin/bash
# Issue 15: the hinge-tight row (scenes24_hinge_tight_run.sh) with the scene voxelized at 48³ instead of 32³
# (--set field.grid_shape=48,48,48: a voxel 0.031 m instead of 0.048 m; the CNN, readout and head otherwise the
# same), on the row's cached pools.  Why: the queries that fail at nearly every seed under the row's G² planner
# (L1#1, L3#1) are narrow passages where every path the planner considers collides by 0.5-20 mm (L1#1) or
# 12-196 mm (L3#1) (reports/manipulator6d_refine/query_options.txt), below the 32³ grid's voxel; whether a finer
# grid lets the metric tell those passages apart.  Values fixed before the run; then the row's planner (G², four
# batched starts, three-leg candidates) on the same checkpoints.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set train.loss=hinge --set paths.tight_positives=0.5 --set field.grid_shape=48,48,48"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight24_voxels48/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight24_voxels48/sweep \
  runs/m6d_refine/hinge_tight_voxels48_k4_legs3_batched_p2 --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true \
  --plan metric_power=2
