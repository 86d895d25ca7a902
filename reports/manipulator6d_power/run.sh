#!/bin/bash
# Dev set (suite seed 1: 1,5,5,5,5,20 scenes), the combo seed-0 checkpoint, metric powers 1, 2, 3.
set -e
cd "$(dirname "$0")/../.."
for p in 1 2 3; do
  [ -f runs/m6d_power/dev_p$p/suite.json ] && continue
  "${PYTHON:-python}" -m robotics suite6d runs/m6d_combo/sweep/s0/ckpt.pt --out runs/m6d_power/dev_p$p --suite-seed 1 \
    --counts 1,5,5,5,5,20 --plan metric_power=$p --no-figures --threads 1 --quiet
done
