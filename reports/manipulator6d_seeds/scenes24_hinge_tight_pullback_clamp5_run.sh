#!/bin/bash
# Issue 15: the pull-back row (scenes24_hinge_tight_pullback_run.sh) with the workspace metric's Cartan clamp bound
# L = 5 instead of the paper's 3 (field.clamp.L=5: g's eigenvalues reach e^{10} ≈ 22,000 instead of e^6 ≈ 403).  Why:
# under G the row fails L5#26 at every seed, 0.11-0.14 deep, and there the learned g is saturated at the clamp's
# bound (eigenvalues 393-403 at the readout point inside the sphere, against ~1 in free space): a cost per unit of
# workspace motion at most ~20x free space's, so a route through the sphere (metric length 19.9) beats RRTConnect's
# collision-free one (64.2); under G² (a bound of e^12) the query passes.  A denser pull-back at plan time
# (--plan readout_density=2) does not pass it (0.10-0.12 deep at every seed).  Value fixed before the run; cached
# pools; the sweep's own suite cut to the L0 query, the row being the G table planner of precondition_run.sh.

# The same commands as scenes24_pullback_variant_run.sh (which they were written out as when run), its sets:
exec "$(dirname "$0")/scenes24_pullback_variant_run.sh" clamp5 --set field.clamp.L=5
