#!/bin/bash
# Issue 15: five more training seeds (5-9) of the hinge-tight row (scenes24_hinge_tight_run.sh, the same settings
# and cached pools), run after its five seeds planned under G² (four batched starts, three-leg candidates) gave
# 96.7% [96.0, 97.4] with the best seed at 97.8%: whether ten seeds keep the mean above 95% and whether any seed
# reaches 98%.  The first five stay the row's figure; these are reported beside them, all of them, none left out.
# The sweep evaluates one refined start under G; then the G² planner of the row on the same checkpoints.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set train.loss=hinge --set paths.tight_positives=0.5"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight24_more/sweep --seeds ${SEEDS:-5-9} $SETS --workers ${WORKERS:-2}
SEEDS="5 6 7 8 9" reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight24_more/sweep \
  runs/m6d_refine/hinge_tight_more_k4_legs3_batched_p2 --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true \
  --plan metric_power=2
