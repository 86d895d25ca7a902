#!/bin/bash
# Issue 15: the 24-scene, 19-point row (scenes24_dense_run.sh) with half of each scene's positives planned
# without the clearance (paths.tight_positives=0.5): every suite query that fails at all five seeds of that
# row has no path that keeps the training clearance of 0.05 (narrow_queries.py), so the metric never saw a
# free path of their kind.  The tight pools are built once first (one process), then the seeds train on
# two workers.  Values fixed before the run, not tuned on the suite.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set paths.tight_positives=0.5"
KEYS="scenes=24 paths.clearance=0.05 paths.perturbed_negatives=0.25 paths.pool_dir=runs/m6d_scenes24/pools paths.tight_positives=0.5"
"${PYTHON:-python}" -c "
import sys
from lorentz.train.config import apply_overrides
from robotics.manipulator6d.regime import Manipulator6DTask, manipulator6d
Manipulator6DTask(apply_overrides(manipulator6d(), sys.argv[1:]))
" $KEYS
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_tight24/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
