#!/bin/bash
# issue 15, the planner's failures as negatives: train seed S with mining on (every 10 epochs, 32
# training-scene queries, the suite's planner), on the reproducible pools of the paper row, then the suite
cd /work/main && . .venv/bin/activate
export OMP_NUM_THREADS=1
for s in "$@"; do
  d=runs/m6d_work/mine_s$s
  start=$(date +%s)
  python -m robotics train manipulator6d --scene T1 --out $d --threads 1 --quiet --no-rerun --no-report \
      --set train.seed=$s --set paths.pool_dir=runs/m6d_work/arm/pools \
      --set paths.mine_every=10 --set paths.mine_queries=32 --json $d.train.json || exit 1
  echo "seed $s train seconds $(( $(date +%s) - start ))"
  start=$(date +%s)
  python -m robotics suite6d $d/ckpt.pt --out $d/suite --threads 1 --no-figures --quiet || exit 1
  echo "seed $s suite seconds $(( $(date +%s) - start ))"
done
