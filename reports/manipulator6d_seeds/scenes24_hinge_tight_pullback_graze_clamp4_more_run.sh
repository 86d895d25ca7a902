#!/bin/bash
# Issue 15: five more training seeds (5-9) of the L = 4 grazing pull-back row (scenes24_hinge_tight_pullback_graze_clamp4_run.sh,
# the same settings and cached pools), run after its five seeds passed 98.2% [97.8, 98.7] with two of five at 98.9% on
# the fine-selecting G planner (select_points=256 on the compiled form: ../manipulator6d_refine/compiled.md): whether ten
# seeds keep the mean and whether 98% at the best seed holds beyond those two.  The first five stay the row's figure;
# these are reported beside them, all of them, none left out.  Values and planner fixed before the run.
SEEDS=5-9 ROW_SEEDS="5 6 7 8 9" PLANNER=compiled exec "$(dirname "$0")/scenes24_pullback_variant_run.sh" graze_clamp4_more \
  --set field.clamp.L=4 --set paths.graze_depth=0.02
