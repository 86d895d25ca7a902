#!/bin/bash
# Issue 15 (plan time): the test suite (91 queries, five training seeds) of the table row under G² with the
# refinement budget adopted on the dev set (dev91_budget_run.sh 1, 2, 3: the least median plan time
# among the variants whose dev passes were within one of the full budget's).
#   budget_run.sh NAME [--plan KEY=VALUE ...]     e.g. budget_run.sh seg64_it5 --plan segments=64 --plan iterations=5
# writes runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_p2_table63_NAME/s<seed>/suite/; each seed's suite
# skipped if its suite.json exists.
set -e
cd "$(dirname "$0")/../.."
NAME=$1
shift
SRC=runs/m6d_hinge_tight24_pullback/sweep
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan metric_power=2"
reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_p2_table63_$NAME $P "$@"
