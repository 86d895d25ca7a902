#!/bin/bash
# Issue 15 (plan time), on the 91-query dev set (suite seed 1) with the pull-back hinge-tight checkpoints, seeds 0
# and 1, under the table row's planner (G², four batched starts, three-leg candidates, 63-node table; dev91_table_run.sh
# passed 177 of 182 query runs with it, refinement 479–507 ms of a 620–660 ms plan, two suites at a time): a smaller
# refinement budget, in three stages, each added after the one before had run.
#   dev91_budget_run.sh [1|2|3|4]
# Stage 1: seg64 (--plan segments=64: levels 8…64 instead of 16…128), it5 (--plan iterations=5: five L-BFGS
#   iterations a level instead of ten), seg64_it5 (both).
#   Rule fixed before the runs: the variant with the least median plan time whose passes (of 182) are within one of
#   the base's 177 is run on the test suite (budget_run.sh); if none is, none is, and the dev figures are reported.
# Stage 2: stage 1 (seg64 178, it5 177 of 182; it5 plan 408 against 645 ms) said the refinement's cost is in its
#   number of field calls, not their size; so fewer calls: it3 (--plan iterations=3) and seg64_it5_lv2
#   (--plan segments=64 --plan iterations=5 --plan refine_levels=2: levels 32 and 64 only).  Rule as in stage 1,
#   over both stages' variants.
# Stage 3: after two stages the rule adopted seg64_it5 (176 of 182, plan 272 against 645 ms, refinement 151 ms,
#   candidate pricing 116 ms); it3 passed 176 in 307 ms, seg64_it5_lv2 175 (out).  The pricing is now the larger
#   part, so seg64_it5_screen4 (the same and --plan via_screen_pieces=4: every via candidate priced with 4 pieces a
#   leg first, the 64 cheapest then with 8).  Rule: it replaces seg64_it5 if its passes are within one of 177 and its
#   median plan time is lower.  (It lost: 174 of 182, 317 ms.)
# Stage 4: with seg64_it5 adopted (272 ms: refinement 151, pricing 116), the two parts once more: seg64_it5_via256
#   (--plan via=256: half the via candidates priced) and seg32_it5 (--plan segments=32 --plan iterations=5: levels
#   4…32).  Rule: the least median plan time among those within one of 177 replaces seg64_it5 on the test suite.
# Each suite skipped if its suite.json exists; the table: dev91_budget_table.py.
cd "$(dirname "$0")/../.."
PY="${PYTHON:-python}"
run() {  # seed name options...
  local s=$1 name=$2
  shift 2
  [ -f runs/m6d_refine_dev91/s${s}_$name/suite.json ] && return 0
  "$PY" -m robotics suite6d runs/m6d_hinge_tight24_pullback/sweep/s$s/ckpt.pt --out runs/m6d_refine_dev91/s${s}_$name \
    --suite-seed 1 --threads 1 --no-figures --quiet "$@"
}
P="--plan via_refine=4 --plan refine_batched=true --plan via_legs=3 --plan metric_power=2 --plan table_nodes=63"
case "${1:-1}" in
  1) variants=("seg64 --plan segments=64" "it5 --plan iterations=5" "seg64_it5 --plan segments=64 --plan iterations=5") ;;
  2) variants=("it3 --plan iterations=3" "seg64_it5_lv2 --plan segments=64 --plan iterations=5 --plan refine_levels=2") ;;
  3) variants=("seg64_it5_screen4 --plan segments=64 --plan iterations=5 --plan via_screen_pieces=4") ;;
  4) variants=("seg64_it5_via256 --plan segments=64 --plan iterations=5 --plan via=256"
                "seg32_it5 --plan segments=32 --plan iterations=5") ;;
  *) echo "usage: $0 [1|2|3|4]" >&2; exit 2 ;;
esac
for v in "${variants[@]}"; do
  set -- $v
  name=$1; shift
  run 0 pullback_p2_table63_$name $P "$@" & run 1 pullback_p2_table63_$name $P "$@" & wait
done
