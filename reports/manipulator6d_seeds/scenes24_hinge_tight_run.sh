#!/bin/bash
# Issue 15: the hinge row (scenes24_hinge_run.sh) with half of each scene's positives planned without the clearance
# (paths.tight_positives=0.5, as scenes24_tight_run.sh).  Why: the tight positives lowered the narrow queries'
# failures (17.1% of their runs against 25.7%) but raised the others' (8.3% against 1.9%); the hinge lowered the
# others' (1.3%).  Whether the two combine.  The pools (with the tight ones) are the 24-scene row's, cached.
# Values fixed before the run.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set train.loss=hinge --set paths.tight_positives=0.5"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight24/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
