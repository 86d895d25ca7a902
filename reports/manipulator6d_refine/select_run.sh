#!/bin/bash
# Issue 15: the G table planner of one preconditioned level (precondition_run.sh's, the rows of
# ../manipulator6d_seeds/scenes24_pullback_variant_run.sh) with the final path chosen by its fine price
# (--plan select_points=1024: every option, initial or refined, priced at about 1,024 points, vertices kept), on the
# 91 certified queries and the checkpoints of the pull-back variants named (default: graze clamp5 graze_clamp5),
# into runs/m6d_refine/hinge_tight_pullback_NAME_k4_legs3_batched_table63_seg64_it5_pc_sel1024/ (each suite skipped
# if done), which are then copied beside this script under the same name.
# The value 1,024 and the option were fixed on the dev set before this ran (select.md).
cd "$(dirname "$0")/../.." || exit 1
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64"
P="$P --plan iterations=5 --plan refine_levels=1 --plan refine_precondition=true --plan select_points=1024"
for name in ${*:-graze clamp5 graze_clamp5}; do
  reports/manipulator6d_refine/rows_run.sh "runs/m6d_hinge_tight24_pullback_$name/sweep" \
    "runs/m6d_refine/hinge_tight_pullback_${name}_k4_legs3_batched_table63_seg64_it5_pc_sel1024" $P
done
