#!/bin/bash
# Issue 15: the pull-back row (scenes24_hinge_tight_pullback_run.sh) with the workspace metric's Cartan clamp bound
# L = 5 instead of the paper's 3 (field.clamp.L=5: g's eigenvalues reach e^{10} ≈ 22,000 instead of e^6 ≈ 403).  Why:
# under G the row fails L5#26 at every seed, 0.11-0.14 deep, and there the learned g is saturated at the clamp's
# bound (eigenvalues 393-403 at the readout point inside the sphere, against ~1 in free space): a cost per unit of
# workspace motion at most ~20x free space's, so a route through the sphere (metric length 19.9) beats RRTConnect's
# collision-free one (64.2); under G² (a bound of e^12) the query passes.  A denser pull-back at plan time
# (--plan readout_density=2) does not pass it (0.10-0.12 deep at every seed).  Value fixed before the run; cached
# pools; the sweep's own suite cut to the L0 query, the row being the G table planner of precondition_run.sh.
set -e
cd "$(dirname "$0")/../.."
SETS="--set scenes=24 --set paths.clearance=0.05 --set train.epochs=1200 --set paths.perturbed_negatives=0.25 --set paths.pool_dir=runs/m6d_scenes24/pools --set field.readout=pullback --set train.loss=hinge --set paths.tight_positives=0.5 --set field.clamp.L=5"
"${PYTHON:-python}" -m lorentz sweep manipulator6d --out runs/m6d_hinge_tight24_pullback_clamp5/sweep --seeds ${SEEDS:-0-4} \
  $SETS --workers ${WORKERS:-2} --eval levels=L0 --eval counts=1 --quiet
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5"
P="$P --plan refine_levels=1 --plan refine_precondition=true"
SEEDS="${ROW_SEEDS:-0 1 2 3 4}" reports/manipulator6d_refine/rows_run.sh runs/m6d_hinge_tight24_pullback_clamp5/sweep \
  runs/m6d_refine/hinge_tight_pullback_clamp5_k4_legs3_batched_table63_seg64_it5_pc $P
