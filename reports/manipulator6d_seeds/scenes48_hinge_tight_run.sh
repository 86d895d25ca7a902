#!/bin/bash
# Issue 15: the hinge-tight row (scenes24_hinge_tight_run.sh) on 48 training scenes instead of 24, the same 4,800
# positives (half of them tight) and 14,400 negatives split over them (100 and 300 a scene).  Why: more scenes gained
# the most of any training change so far (1 → 6 scenes +5.7 points, 6 → 24 +2.2), and the failures left under the
# row's G² planner are narrow passages of the suite's levels, of which 48 scenes show the metric twice as many.
# Values fixed before the run; then the row's planner (G², four batched starts, three-leg candidates) on the same
# checkpoints, as for the 24-scene row.  Pools first, by a one-epoch training run, so that the sweep's tasks find them.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=48 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes48/pools --set field.readout=arm_dense --set train.loss=hinge --set paths.tight_positives=0.5"
PY="${PYTHON:-python}"
"$PY" -m robotics train manipulator6d --out runs/m6d_scenes48/poolbuild $SETS --set train.epochs=1 --no-rerun --no-report --quiet
"$PY" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight48/sweep --seeds ${SEEDS:-0-4} $SETS --workers ${WORKERS:-2}
SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight48/sweep \
  runs/m6d_refine/hinge_tight48_k4_legs3_batched_p2 --plan via_refine=4 --plan via_legs=3 --plan refine_batched=true \
  --plan metric_power=2
