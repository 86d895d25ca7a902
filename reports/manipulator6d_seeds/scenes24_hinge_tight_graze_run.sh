#!/bin/bash
# Issue 15: the hinge row with half tight positives (scenes24_hinge_tight_run.sh) with its bent negatives kept only
# where they graze (paths.graze_depth=0.02: the deepest 20-point sample at most 0.02 inside a sphere).  Why: with
# four refined starts (reports/manipulator6d_refine/) 13 of the 19 failures the metric is to blame for are grazes
# 0.000–0.010 deep, and RRTConnect's own paths refined under the metric end 0.000–0.002 from a sphere: the learned
# cost rises only inside the obstacles.  The positives keep 0.05 (half of them) and the negatives went deep; shallow
# negatives, each to cost twice every positive under the hinge, should put the rise between the two.  Value fixed
# before the run; cached pools.  Evaluated by the sweep (one refined start) and then with four
# (reports/manipulator6d_refine/rows_run.sh runs/m6d_graze24/sweep runs/m6d_refine/graze_k4 --plan via_refine=4).
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set train.loss=hinge --set paths.tight_positives=0.5 --set paths.graze_depth=0.02"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_graze24/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
