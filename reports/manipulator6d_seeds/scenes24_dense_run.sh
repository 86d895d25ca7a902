#!/bin/bash
# Issue 15: the 24-scene row (clearance 0.05, bent negatives, 1,200 epochs, scenes=24) with the arm read at
# 19 points instead of 11 (field.readout=arm_dense: the upper arm and forearm at every eighth of their
# length), on the 24-scene row's pools.  Seed 0 alone first, then the rest on two workers.
# (The five seeds of 2026-12-24 ran from a copy of the tree whose `arm` table was the dense one, before the
# option existed; a 15-epoch run of the option gives that copy's weights bit for bit.)
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_dense/sweep --seeds 0 $SETS --workers 1
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_dense/sweep --seeds 0-4 $SETS --workers 2
