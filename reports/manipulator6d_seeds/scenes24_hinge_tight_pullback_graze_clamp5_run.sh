#!/bin/bash
# Issue 15: the pull-back row (scenes24_hinge_tight_pullback_run.sh) with both changes of
# scenes24_hinge_tight_pullback_graze_run.sh (grazing bent negatives, paths.graze_depth=0.02) and
# scenes24_hinge_tight_pullback_clamp5_run.sh (the workspace metric's clamp bound field.clamp.L=5), which fixed
# different failures of the G table planner: the grazing negatives passed L1#1 at three seeds of five (none before),
# the bound passed L5#26 at the two seeds run when this began (none before; there g sat at the old bound e^6).  Values
# fixed before the run (those two rows'); cached pools; the sweep's own suite cut to the L0 query, the row being the
# G table planner of precondition_run.sh on the 91 certified queries.

# The same commands as scenes24_pullback_variant_run.sh (which they were written out as when run), its sets:
exec "$(dirname "$0")/scenes24_pullback_variant_run.sh" graze_clamp5 --set field.clamp.L=5 --set paths.graze_depth=0.02
