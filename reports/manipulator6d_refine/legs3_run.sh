#!/bin/bash
# Issue 15: four refined starts with three-leg via candidates beside the two-leg ones (--plan via_refine=4
# --plan via_legs=3) on the 91-query suite, on the checkpoints of the hinge-tight and hinge rows, as run.sh.
# Chosen on the larger dev set (dev91_run.sh: suite seed 1, 91 queries, hinge-tight seeds 0 and 1): 175 of 182
# query runs pass against 173 with two legs alone; the rule fixed before that dev run was "adopt at >= 2 more".
cd "$(dirname "$0")/../.." || exit 1
R=reports/manipulator6d_refine/rows_run.sh
$R runs/m6d_hinge_tight24/sweep runs/m6d_refine/hinge_tight_k4_legs3 --plan via_refine=4 --plan via_legs=3
$R runs/m6d_hinge24/sweep runs/m6d_refine/hinge_k4_legs3 --plan via_refine=4 --plan via_legs=3
# 2026-12-24 10:21: the grazing row's checkpoints (../manipulator6d_seeds/scenes24_hinge_tight_graze_run.sh) too
$R runs/m6d_graze24/sweep runs/m6d_refine/graze_k4_legs3 --plan via_refine=4 --plan via_legs=3
