#!/bin/bash
cd /work/main && . .venv/bin/activate
export OMP_NUM_THREADS=1
for s in "$@"; do
  python -m robotics suite6d runs/m6d_work/arm_s$s/ckpt.pt --out runs/m6d_work/arm_s$s/suite_norefine --plan refine=false \
      --no-figures --quiet || exit 1
done
