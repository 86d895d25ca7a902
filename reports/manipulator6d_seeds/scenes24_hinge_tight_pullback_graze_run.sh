#!/bin/bash
# Issue 15: the pull-back row (scenes24_hinge_tight_pullback_run.sh: 24 scenes, clearance 0.05, bent negatives,
# 1,200 epochs, the hinge loss, half the positives tight, field.readout=pullback) with its bent negatives kept only
# where they graze (paths.graze_depth=0.02, as scenes24_hinge_tight_graze_run.sh did for the arm readout).  Why: under
# G (the planner that meets the length and the time) the pull-back row's best seed passes 96.7%, not 98%; its
# failures are grazes of a few millimetres on narrow queries (L1#1, L5#26, L3#0), and on the arm readout the grazing
# negatives gained 2.2 points under G (95.6% against 93.4%, four batched starts, three-leg candidates).  Value fixed
# before the run; cached pools.  The sweep's own suite is cut to the one L0 query (--eval levels=L0 --eval counts=1):
# the row is the G table planner of precondition_run.sh on the 91 certified queries, run after it by rows_run.sh.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=pullback --set train.loss=hinge --set paths.tight_positives=0.5 --set paths.graze_depth=0.02"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight24_pullback_graze/sweep --seeds ${SEEDS:-0-4} \
  $SETS --workers ${WORKERS:-2} --eval levels=L0 --eval counts=1 --quiet
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5"
P="$P --plan refine_levels=1 --plan refine_precondition=true"
SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight24_pullback_graze/sweep \
  runs/m6d_refine/hinge_tight_pullback_graze_k4_legs3_batched_table63_seg64_it5_pc $P
