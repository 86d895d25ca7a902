#!/bin/bash
# Issue 15 (plan time), after the pull-back's quadratic form was written out (commits 4386afd, ce39c3e, e77167d:
# a refinement call now costs mostly fixed overhead, the same at 8 as at 64 segments): the refinement on fewer
# coarse-to-fine levels, interleaved against the adopted budget in one process (bench_plan6d_configs.py) on the
# dev set (suite seed 1, 91 queries) of the pull-back checkpoints of seeds 0 and 1, the G² table row.
#   bench_levels_run.sh A_EXTRA B_EXTRA NAME      e.g. bench_levels_run.sh "" "refine_levels=2" l4_vs_l2
# writes reports/manipulator6d_refine/bench_levels/s<seed>_NAME.txt (both seeds at once, one core each).
cd "$(dirname "$0")/../.." || exit 1
ROW="via_refine=4 refine_batched=true via_legs=3 metric_power=${POWER:-2} table_nodes=63 segments=64 iterations=5"
for s in 0 1; do
  (
    out=reports/manipulator6d_refine/bench_levels/s${s}_$3.txt
    cmd="python benchmarks/bench_plan6d_configs.py runs/m6d_hinge_tight24_pullback/sweep/s$s/ckpt.pt runs/m6d_refine_dev91/s${s}_pullback_p2_table63/suite.json --a $ROW $1 --b $ROW $2"
    echo "\$ $cmd   ($(date -u '+%Y-%m-%d %H:%M'), beside the other seed's run)" > "$out"
    OMP_NUM_THREADS=1 $cmd >> "$out" 2> "runs/bench_levels_s${s}_$3.log"
  ) &
done
wait
