#!/bin/bash
# Issue 15 (plan time): the table rows with the preconditioned refinement on one level (--plan refine_levels=1
# --plan refine_precondition=true; adopted on the dev set, 2026-12-25 03:18: 177 of 182 dev query runs pass as with
# three levels, in 0.81x the plan time interleaved) and the bounded pricing of the candidates (via_stages=4, the
# default now: the same candidates, 91 of 91 dev paths identical), on the test suite (91 queries, five training
# seeds): the G row, then G².  Each suite skipped if done.
#   precondition_run.sh [TAG [ROWS [--plan KEY=VALUE ...]]]   TAG (default pc) names the runs *_seg64_it5_TAG; ROWS
#   (default "g g2") which rows; the options after them are added to both.  WORKERS (rows_run.sh, default 2) suites
#   at a time.  Run: pc at 948af65 (04:02-04:30, two suites at a time); pc_again (G, WORKERS=1) beside pc_it3
#   (G, --plan iterations=3, WORKERS=1) at 9e4c2cc (04:38-).
set -e
TAG=${1:-pc}
ROWS=${2:-g g2}
shift $(($# < 2 ? $# : 2))
cd "$(dirname "$0")/../.."
SRC=runs/m6d_hinge_tight24_pullback/sweep
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5"
P="$P --plan refine_levels=1 --plan refine_precondition=true"
for row in $ROWS; do
  case $row in
    g) reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_$TAG \
         $P "$@" ;;
    g2) reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_p2_table63_seg64_it5_$TAG \
         $P --plan metric_power=2 "$@" ;;
    *) echo "unknown row $row (g, g2)" >&2; exit 2 ;;
  esac
done
