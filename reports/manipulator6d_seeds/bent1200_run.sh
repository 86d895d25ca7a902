#!/bin/bash
# Issue 15: the best three-seed variant (bent negatives, 1,200 epochs) over five training seeds on the
# reproduction's work-budget pools (built by `python -m lorentz reproduce --out runs/paper --parts 6d`).
cd "$(dirname "$0")/../.."
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_combo/bent1200 --seeds 0-4 --set train.epochs=1200 \
  --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/paper/manipulator6d/pools --workers 2
