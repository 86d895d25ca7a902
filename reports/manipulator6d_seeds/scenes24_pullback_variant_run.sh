#!/bin/bash
# Issue 15: a variant of the pull-back row (scenes24_hinge_tight_pullback_run.sh: 24 scenes, clearance 0.05, bent
# negatives, 1,200 epochs, the hinge loss, half the positives tight, field.readout=pullback) trained over five seeds
# and planned by the G table planner of one preconditioned level (../manipulator6d_refine/precondition_run.sh's) on
# the 91 certified queries.
#   scenes24_pullback_variant_run.sh NAME --set KEY=VALUE ...
# trains runs/m6d_hinge_tight24_pullback_NAME/sweep (its own suite cut to the L0 query; the sweep resumes what it
# wrote), then the suites into runs/m6d_refine/hinge_tight_pullback_NAME_k4_legs3_batched_table63_seg64_it5_pc
# (each skipped if done); with PLANNER=select the suites of select_run.sh instead (the final path chosen by its fine
# price), with PLANNER=compiled those of compiled_run.sh (select_points=256 on the compiled form).  WORKERS (default 2) tasks at a time, SEEDS (default 0-4), ROW_SEEDS (default 0 1 2 3 4).
set -e
NAME=$1
shift
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=pullback --set train.loss=hinge --set paths.tight_positives=0.5"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out "runs/m6d_hinge_tight24_pullback_$NAME/sweep" --seeds "${SEEDS:-0-4}" \
  $SETS "$@" --workers "${WORKERS:-2}" --eval levels=L0 --eval counts=1 --quiet
if [ "${PLANNER:-}" = select ]; then  # that planner choosing its final path by the fine price (select_run.sh) instead
  SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/select_run.sh "$NAME"
  exit
fi
if [ "${PLANNER:-}" = compiled ]; then  # that planner at select_points=256 on the compiled form (compiled_run.sh)
  SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/compiled_run.sh "$NAME"
  exit
fi
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5"
P="$P --plan refine_levels=1 --plan refine_precondition=true"
SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/rows_run.sh "runs/m6d_hinge_tight24_pullback_$NAME/sweep" \
  "runs/m6d_refine/hinge_tight_pullback_${NAME}_k4_legs3_batched_table63_seg64_it5_pc" $P
