#!/bin/bash
# Issue 15: the pull-back row (scenes24_hinge_tight_pullback_run.sh: 24 scenes, clearance 0.05, bent negatives,
# 1,200 epochs, the hinge loss, half the positives tight, field.readout=pullback) with its bent negatives kept only
# where they graze (paths.graze_depth=0.02, as scenes24_hinge_tight_graze_run.sh did for the arm readout).  Why: under
# G (the planner that meets the length and the time) the pull-back row's best seed passes 96.7%, not 98%; its
# failures are grazes of a few millimetres on narrow queries (L1#1, L5#26, L3#0), and on the arm readout the grazing
# negatives gained 2.2 points under G (95.6% against 93.4%, four batched starts, three-leg candidates).  Value fixed
# before the run; cached pools.  The sweep's own suite is cut to the one L0 query (--eval levels=L0 --eval counts=1):
# the row is the G table planner of precondition_run.sh on the 91 certified queries, run after it by rows_run.sh.

# The same commands as scenes24_pullback_variant_run.sh (which they were written out as when run), its sets:
exec "$(dirname "$0")/scenes24_pullback_variant_run.sh" graze --set paths.graze_depth=0.02
