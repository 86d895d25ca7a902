#!/bin/bash
# Issue 15: the 24-scene seed-0 checkpoint's suite planned without refinement (the via candidates alone),
# for the planning time on a machine with one other job (the sweeps ran six at once).
set -e
cd "$(dirname "$0")/../.."
"${PYTHON:-python}" -m robotics suite6d runs/m6d_scenes24/sweep/s0/ckpt.pt --out runs/m6d_scenes24/norefine_s0 \
    --plan refine=false --no-figures --threads 1 --quiet
