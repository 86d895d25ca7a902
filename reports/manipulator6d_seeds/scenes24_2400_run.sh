#!/bin/bash
# Issue 15: the 24-scene variant (scenes24_run.sh) trained twice as long, 2,400 epochs, on its pools;
# seeds 0 and 1 on two workers (a first look, not a five-seed row).
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=2400 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_scenes24_2400/sweep --seeds ${SEEDS:-0-1} $SETS --workers 2
