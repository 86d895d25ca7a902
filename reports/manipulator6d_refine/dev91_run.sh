#!/bin/bash
# Issue 15: three-leg via candidates beside the two-leg ones with four refined starts (--plan via_legs=3), against
# four starts alone, on a larger dev set: suite seed 1 with the test suite's counts (1/10/10/10/10/50, 91 queries;
# its first 41 are dev_run.sh's), hinge-tight checkpoints of seeds 0 and 1.  Why: with four starts, 11 of the 30
# failing query runs of the test row are the search's (failures.py: RRTConnect's path refined under the metric is
# free and cheaper), L5#41 at every seed; two-leg candidates bend once, and a path around two spheres may need
# two bends.  The 41-query dev set is saturated (1 failure a seed with four starts), hence the larger one.
# Values fixed before the run.
cd "$(dirname "$0")/../.." || exit 1
PY="${PYTHON:-python}"
run() {  # seed name options...
  local s=$1 name=$2
  shift 2
  "$PY" -m robotics suite6d runs/m6d_hinge_tight24/sweep/s$s/ckpt.pt --out runs/m6d_refine_dev91/s${s}_$name \
    --suite-seed 1 --threads 1 --no-figures --quiet "$@"
}
run 0 k4 --plan via_refine=4 & run 1 k4 --plan via_refine=4 & wait
run 0 k4_legs3 --plan via_refine=4 --plan via_legs=3 & run 1 k4_legs3 --plan via_refine=4 --plan via_legs=3 & wait
