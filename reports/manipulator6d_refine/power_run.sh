#!/bin/bash
# Issue 15: the grazing row's checkpoints planned under G² (--plan metric_power=2) with four batched starts and
# three-leg candidates.  Chosen on the dev set (dev91_power_run.sh: 181 of 182 query runs against 174 under G, the
# value p = 2 fixed before that run and never varied); the test suite has not seen it.
cd "$(dirname "$0")/../.."
reports/manipulator6d_refine/rows_run.sh runs/m6d_graze24/sweep runs/m6d_refine/graze_k4_legs3_batched_p2 \
  --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan metric_power=2
