#!/bin/bash
# Issue 15: the fine-selecting G table planner of select_run.sh with select_points=${SELECT:-256} (256 against 1,024
# fixed on the dev set: the same passes, 0.875-0.88x the time, bench_select/dev_*_select256_vs_1024.txt) and the
# pull-back's quadratic form by the compiled loop (robotics.manipulator6d.compiled_form, the default since 9cae193),
# on the 91 certified queries and the checkpoints of the pull-back variants named (default: graze_clamp4), into
# runs/m6d_refine/hinge_tight_pullback_NAME_k4_legs3_batched_table63_seg64_it5_pc_sel${SELECT}_compiled/ (each suite
# skipped if done); read them with reports/manipulator6d_seeds/summarise.py.
cd "$(dirname "$0")/../.." || exit 1
SELECT=${SELECT:-256}
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64"
P="$P --plan iterations=5 --plan refine_levels=1 --plan refine_precondition=true --plan select_points=$SELECT"
for name in ${*:-graze_clamp4}; do
  reports/manipulator6d_refine/rows_run.sh "runs/m6d_hinge_tight24_pullback_$name/sweep" \
    "runs/m6d_refine/hinge_tight_pullback_${name}_k4_legs3_batched_table63_seg64_it5_pc_sel${SELECT}_compiled" $P
done
