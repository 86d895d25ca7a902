#!/bin/bash
# Issue 15: the best three-seed variant (bent negatives, 1,200 epochs) with clearance 0.05, over five
# training seeds. Seed 0 alone first (it builds the pools once), then the rest on two workers.
set -e
cd "$(dirname "$0")/../.."
SETS="--set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_combo/pools"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_combo/sweep --seeds 0 $SETS --workers 1
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_combo/sweep --seeds 0-4 $SETS --workers 2
