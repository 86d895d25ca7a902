#!/bin/bash
# Issue 15: refine several via candidates instead of one (--plan via_refine=K), on the dev set (suite seed 1,
# 1/5/5/5/5/20 scenes, 41 queries), with the checkpoints of the hinge row with half tight positives
# (scenes24_hinge_tight_run.sh), seeds 0 and 1.  Why: refining the suite's RRTConnect path under the learned metric
# gives a free path cheaper than the planner's colliding one on 4 of 6 failures of seed 0 (L2#1, L4#5, L5#41,
# L5#46), so the search, not the metric, loses them: the cheapest unrefined candidate is not the cheapest refined.
# K = 1 (the default), 4 and 8, fixed before the run.  Two suites at a time.
cd "$(dirname "$0")/../.."
PY="${PYTHON:-python}"
run() {  # seed K
  "$PY" -m robotics suite6d runs/m6d_hinge_tight24/sweep/s$1/ckpt.pt --out runs/m6d_refine_dev/s$1_k$2 \
    --suite-seed 1 --counts 1,5,5,5,5,20 --plan via_refine=$2 --threads 1 --no-figures --quiet
}
for s in 0 1; do
  run $s 1 & run $s 4 & wait
  run $s 8
done
