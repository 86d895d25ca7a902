#!/bin/bash
# Issue 15: the 24-scene, 19-point row (scenes24_dense_run.sh) with the planner's own failures as negatives
# on every training scene: every 20 epochs the via planner (no refinement) plans 64 training-scene queries,
# spread over the 24 scenes in turn, and the plans that collide join their scene's negatives (a quarter of
# each batch once there are enough).  Values fixed before the run, not tuned on the suite.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set paths.mine_every=20 --set paths.mine_queries=64 --set paths.mine_refine=false"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_mine24/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
