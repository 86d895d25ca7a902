#!/bin/bash
# Issue 15: the pull-back row (scenes24_hinge_tight_pullback_run.sh) with both changes of
# scenes24_hinge_tight_pullback_graze_run.sh (grazing bent negatives, paths.graze_depth=0.02) and
# scenes24_hinge_tight_pullback_clamp5_run.sh (the workspace metric's clamp bound field.clamp.L=5), which fixed
# different failures of the G table planner: the grazing negatives passed L1#1 at three seeds of five (none before),
# the bound passed L5#26 at the two seeds run when this began (none before; there g sat at the old bound e^6).  Values
# fixed before the run (those two rows'); cached pools; the sweep's own suite cut to the L0 query, the row being the
# G table planner of precondition_run.sh on the 91 certified queries.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=pullback --set train.loss=hinge --set paths.tight_positives=0.5 --set field.clamp.L=5 --set paths.graze_depth=0.02"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight24_pullback_graze_clamp5/sweep --seeds ${SEEDS:-0-4} \
  $SETS --workers ${WORKERS:-2} --eval levels=L0 --eval counts=1 --quiet
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5"
P="$P --plan refine_levels=1 --plan refine_precondition=true"
SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight24_pullback_graze_clamp5/sweep \
  runs/m6d_refine/hinge_tight_pullback_graze_clamp5_k4_legs3_batched_table63_seg64_it5_pc $P
