#!/bin/bash
# Issue 15: finer refinement with four refined starts (--plan via_refine=4 --plan segments=S), on the dev set (suite
# seed 1, 41 queries) with the hinge-tight checkpoints of seeds 0 and 1, as dev_run.sh.  Why: with four starts the
# 91-query suite passed 425 of 455 query runs against 418, and most failures left are grazes (0.000–0.010 deep);
# a refinement of 128 segments moves the arm's tip up to ~8 cm a segment, so the midpoint rule can price a segment
# whose middle is clear and whose end is not: on seed 4's eight failures, 512 segments pass four (L2#1, L3#0, L5#24,
# L5#33).  S = 256 and 512, fixed before the run; K = 4 and S = 128 is dev_run.sh's.
cd "$(dirname "$0")/../.." || exit 1
PY="${PYTHON:-python}"
run() {  # seed segments
  "$PY" -m robotics suite6d runs/m6d_hinge_tight24/sweep/s$1/ckpt.pt --out runs/m6d_refine_dev/s$1_k4_seg$2 \
    --suite-seed 1 --counts 1,5,5,5,5,20 --plan via_refine=4 --plan segments=$2 --threads 1 --no-figures --quiet
}
run 0 256 & run 1 256 & wait
run 0 512 & run 1 512 & wait
