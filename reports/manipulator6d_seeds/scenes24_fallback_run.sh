#!/bin/bash
# Issue 15: the 24-scene, 19-point row (scenes24_dense_run.sh) with the clearance kept only where a query allows
# it (paths.clearance_fallback=true): query ends are drawn free for the true arm, and a query whose ends come
# closer than 0.05 to a sphere, or that RRTConnect for the inflated arm does not solve within its budget, is
# planned for the true arm instead.  Why: the suite failures concentrate in the queries that have no path
# keeping the clearance (narrow_queries.md); tight_positives (half of all positives without clearance) moved
# failures to the other queries.  The pools are built once first (one process), then the seeds train on two
# workers.  Values fixed before the run, not tuned on the suite.
set -e
cd "$(dirname "$0")/../.."
KEYS="scenes=24 paths.clearance=0.05 paths.perturbed_negatives=0.25 paths.pool_dir=runs/m6d_scenes24/pools paths.clearance_fallback=true"
"${PYTHON:-python}" -c "
import sys
from lorentz.train.config import apply_overrides
from robotics.manipulator6d.regime import Manipulator6DTask, manipulator6d
Manipulator6DTask(apply_overrides(manipulator6d(), sys.argv[1:]))
" $KEYS
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set paths.clearance_fallback=true"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_fallback24/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
