#!/bin/bash
# Issue 15: G² (--plan metric_power=2) with four batched starts and three-leg candidates on the checkpoints the dev
# set measured it with (the hinge-tight row, runs/m6d_hinge_tight24/sweep; dev91_power_run.sh: 181 of 182 against
# 174).  The test row of power_run.sh used the grazing row's checkpoints instead and gained nothing (its seeds
# 86, 87, 88, 88 of 91 against 87, 88, 86, 89): this row tests the dev finding where it was made.
cd "$(dirname "$0")/../.."
reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight24/sweep runs/m6d_refine/hinge_tight_k4_legs3_batched_p2 \
  --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan metric_power=2
