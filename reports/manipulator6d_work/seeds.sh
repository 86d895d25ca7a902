#!/bin/bash
# more training seeds of the paper's 6D row on the same reproducible pools, each with its suite
cd /work/main && . .venv/bin/activate
export OMP_NUM_THREADS=1
for s in "$@"; do
  python -m robotics train manipulator6d --scene T1 --out runs/m6d_work/arm_s$s --quiet --no-rerun --no-report \
      --set train.seed=$s --set paths.pool_dir=runs/m6d_work/arm/pools || exit 1
  python -m robotics suite6d runs/m6d_work/arm_s$s/ckpt.pt --out runs/m6d_work/arm_s$s/suite --no-figures --quiet || exit 1
done
