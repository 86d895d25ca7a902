#!/bin/bash
# Issue 15: five more training seeds (5-9) of the grazing row (scenes24_hinge_tight_graze_run.sh, the same settings
# and cached pools), run after its five seeds gave 94.95% [92.3, 97.4] (four starts, three-leg candidates) and
# 95.6% [94.3, 96.9] (the same, batched): the interval of five seeds spans the 95% target, so ten say more.  The
# first five stay the row's figure; these are reported beside them, all of them, none left out.  The sweep
# evaluates one refined start; then the planner of the batched row on the same checkpoints:
#   SEEDS="5 6 7 8 9" reports/manipulator6d_refine/rows_run.sh runs/m6d_graze24_more/sweep \
#     runs/m6d_refine/graze_more_k4_legs3_batched --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=arm_dense --set train.loss=hinge --set paths.tight_positives=0.5 --set paths.graze_depth=0.02"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_graze24_more/sweep --seeds ${SEEDS:-5-9} $SETS --workers ${WORKERS:-2}
SEEDS="5 6 7 8 9" reports/manipulator6d_refine/rows_run.sh runs/m6d_graze24_more/sweep \
  runs/m6d_refine/graze_more_k4_legs3_batched --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true
