#!/bin/bash
# Issue 15: the best five-seed variant (clearance 0.05, bent negatives, 1,200 epochs) trained on 24
# scenes instead of T1 alone (scenes=24: T1 and 23 scenes of the suite levels L1-L5 in turn, drawn from a seed
# stream the suite does not use; the same 4,800 positives and 14,400 negatives, split evenly).
# Seed 0 alone first (it builds the pools once), then the rest on two workers.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_scenes24/sweep --seeds 0 $SETS --workers 1
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_scenes24/sweep --seeds 0-4 $SETS --workers 2
