#!/bin/bash
# Issue 15: six training scenes (scenes_run.sh) with a wider Cartan clamp, L = 4 instead of the paper's 3.
# Why: inside the obstacles that the failing paths cross, the six-scene metric sits at the clamp's ceiling
# (eigenvalues 360-403 against e^6 = 403), so it cannot price a crossing higher; L = 4 raises the ceiling
# to e^8 = 2981. The same pools as scenes_run.sh (runs/m6d_scenes/pools); five seeds on one worker.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=6 --set field.clamp.L=4 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes/pools"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_scenes_L4/sweep --seeds 0-4 $SETS --workers ${WORKERS:-1}
