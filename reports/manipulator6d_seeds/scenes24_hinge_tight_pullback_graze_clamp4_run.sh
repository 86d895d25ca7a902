#!/bin/bash
# Issue 15: the pull-back row with grazing bent negatives (paths.graze_depth=0.02) and the workspace metric's clamp bound
# between the paper's and the L = 5 row's, field.clamp.L=4 (g's eigenvalues up to e^8 ≈ 2,981).  Why: with L = 3 the
# grazing row fails L5#26 at every seed, where g sits at the bound e^6 inside the sphere, and L = 5 passes it at every
# seed but fails L1#1 and L5#41 instead, failures of the search that the steeper walls cause
# (../manipulator6d_refine/select.md).  Values fixed before the run; planned by the G table planner choosing its final
# path by the fine price (PLANNER=select: ../manipulator6d_refine/select_run.sh), the planner fixed on the dev set.
PLANNER=select exec "$(dirname "$0")/scenes24_pullback_variant_run.sh" graze_clamp4 --set field.clamp.L=4 --set paths.graze_depth=0.02
