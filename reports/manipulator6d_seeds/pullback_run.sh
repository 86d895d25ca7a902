#!/bin/bash
# Issue 15: the pull-back readout (field.readout=pullback) at the paper's other settings, over five
# training seeds, on the reproduction's work-budget pools (the paper row's pools, so the rows compare).
set -e
cd "$(dirname "$0")/../.."
SETS="--set field.readout=pullback --set paths.pool_dir=runs/paper/manipulator6d/pools"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_pullback/sweep --seeds 0-4 $SETS --workers ${WORKERS:-1}
