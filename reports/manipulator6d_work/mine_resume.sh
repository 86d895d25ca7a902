#!/bin/bash
# seed S of mine.sh, continued from its checkpoint (it was stopped at epoch 25 to free the CPU), then the suite
cd /work/main && . .venv/bin/activate
export OMP_NUM_THREADS=1
s=$1; d=runs/m6d_work/mine_s$s
start=$(date +%s)
python -m robotics train manipulator6d --scene T1 --out $d --threads 1 --quiet --no-rerun --no-report --resume \
    --set train.seed=$s --set paths.pool_dir=runs/m6d_work/arm/pools \
    --set paths.mine_every=10 --set paths.mine_queries=32 --json $d.train_resume.json || exit 1
echo "seed $s train seconds (resumed part) $(( $(date +%s) - start ))"
start=$(date +%s)
python -m robotics suite6d $d/ckpt.pt --out $d/suite --threads 1 --no-figures --quiet || exit 1
echo "seed $s suite seconds $(( $(date +%s) - start ))"
