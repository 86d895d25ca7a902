#!/bin/bash
# Issue 15: five more training seeds (5-9) of the pull-back hinge-tight row (scenes24_hinge_tight_pullback_run.sh, the
# same settings and cached pools), run after its five seeds planned under G² (four batched starts, three-leg
# candidates) gave 97.6% [96.9, 98.2] with one seed of five at 98.9%: whether ten seeds keep the mean and whether
# 98% at the best seed holds beyond one seed.  The first five stay the row's figure; these are reported beside them,
# all of them, none left out.  The sweep's own evaluation is cut to the one L0 query (--eval, to save the cores'
# time: the one-start suite under G is not run for these seeds); then the row's G² planner on the field itself.
# Values fixed before the run.  Run on 2026-12-24 in two parts, SEEDS=5-7 ROW_SEEDS="5 6 7", then SEEDS=8-9 ROW_SEEDS="8 9".
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=pullback --set train.loss=hinge --set paths.tight_positives=0.5"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight24_pullback_more/sweep --seeds ${SEEDS:-5-9} $SETS \
  --workers ${WORKERS:-2} --eval levels=L0 --eval counts=1
SEEDS="${ROW_SEEDS:-5 6 7 8 9}" reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight24_pullback_more/sweep \
  runs/m6d_refine/hinge_tight_pullback_more_k4_legs3_batched_p2 --plan via_refine=4 --plan via_legs=3 \
  --plan refine_batched=true --plan metric_power=2
