#!/bin/bash
# Issue 15: the 24-scene, 19-point row (scenes24_dense_run.sh) trained with the pairwise hinge loss instead of the
# paper's ratio of means (train.loss=hinge; lorentz.train.loss): every negative of a batch must cost at least twice
# every positive, each pair on its own.  Why: the ratio of the batch means lets many expensive negatives hide a few
# cheap ones, and the suite's failures are cheap colliding paths (on most, the planner's colliding path costs less
# than RRTConnect's free one); the hinge's gradient comes only from the pairs that violate the margin.  The pools are
# the 24-scene row's.  Values fixed before the run.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set train.loss=hinge"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge24/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
