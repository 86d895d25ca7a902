#!/bin/bash
# Issue 15: the pull-back readout (field.readout=pullback) with the hinge-tight row's other settings
# (scenes24_hinge_tight_run.sh: 24 scenes, clearance 0.05, bent negatives, 1,200 epochs, the hinge loss, half
# the positives tight) and its cached pools.  Why: the pull-back was compared only at the paper's settings (67.9%
# against the arm readout's 69.0%), where neither read more than one scene; it transfers across scenes by
# construction, so the 24 scenes may serve it differently.  Values fixed before the run; then the row's planner
# (G², four batched starts, three-leg candidates) on the same checkpoints.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=pullback --set train.loss=hinge --set paths.tight_positives=0.5"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight24_pullback/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight24_pullback/sweep \
  runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_p2 --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true \
  --plan metric_power=2
