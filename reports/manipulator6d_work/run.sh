#!/bin/bash
# 6D at the paper's settings with the reproducible pools, then the pull-back readout on the same pools,
# each with its suite; every step resumes from what it wrote (pools cached, checkpoints, suite dirs)
set -x
cd /work/main && . .venv/bin/activate
export OMP_NUM_THREADS=1
python -m robotics train manipulator6d --scene T1 --out runs/m6d_work/arm --quiet --no-rerun || exit 1
python -m robotics train manipulator6d --scene T1 --out runs/m6d_work/pullback --quiet --no-rerun \
    --set field.readout=pullback --set paths.pool_dir=runs/m6d_work/arm/pools || exit 1
python -m robotics suite6d runs/m6d_work/arm/ckpt.pt --out runs/m6d_work/arm/suite --no-figures --quiet
python -m robotics suite6d runs/m6d_work/pullback/ckpt.pt --out runs/m6d_work/pullback/suite --no-figures --quiet
