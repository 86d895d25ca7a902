#!/bin/bash
# Issue 15, plan time: the grazing row's checkpoints (../manipulator6d_seeds/scenes24_hinge_tight_graze_run.sh) with
# four starts and three-leg candidates as legs3_run.sh ran them, the four refined in one batched L-BFGS
# (--plan refine_batched=true).  Chosen on the dev set (dev91_batched_run.sh: 345 of 364 against 348, the
# refinement 1.65x faster; the batched paths cost the same or less, median ratio 1.000).  Then the same-run
# time ratio on one seed's 91 queries (benchmarks/bench_plan6d_configs.py, A sequential, B batched).
cd "$(dirname "$0")/../.."
R=reports/manipulator6d_refine/rows_run.sh
PY="${PYTHON:-python}"
case "${1:-row}" in
  row) $R runs/m6d_graze24/sweep runs/m6d_refine/graze_k4_legs3_batched --plan via_refine=4 --plan via_legs=3 \
         --plan refine_batched=true ;;
  bench) "$PY" benchmarks/bench_plan6d_configs.py runs/m6d_graze24/sweep/s1/ckpt.pt \
           runs/m6d_refine/graze_k4_legs3/s1/suite/suite.json --a via_refine=4 via_legs=3 \
           --b via_refine=4 via_legs=3 refine_batched=true ;;
esac
