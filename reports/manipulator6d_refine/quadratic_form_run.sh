#!/bin/bash
# Issue 15 (plan time): the two table rows with the adopted budget (segments=64 iterations=5), G² and G, on the
# test suite (91 queries, five training seeds) again after the planner prices δᵀG^pδ without forming G
# (commits 4386afd, ce39c3e, e77167d, 6a2bd94: the readout points' twist and wrench, the table read by row
# gathers, the derivatives written out).  The same planner settings as the *_seg64_it5 rows; only the arithmetic
# changed (the costs agree to rounding), so the passes should be those rows' up to where rounding sends the
# refinement elsewhere, and the time is what is measured.  Two suites at a time; each skipped if done.
#   quadratic_form_run.sh [TAG]   TAG (default qf) names the runs: *_seg64_it5_TAG.  qf: at commit 6a2bd94
#   (2026-12-25 00:55-01:27); qf2: at b1c7451, the table stack read in one pass (01:34-).
set -e
TAG=${1:-qf}
cd "$(dirname "$0")/../.."
SRC=runs/m6d_hinge_tight24_pullback/sweep
P="--plan via_refine=4 --plan via_legs=3 --plan refine_batched=true --plan table_nodes=63 --plan segments=64 --plan iterations=5"
reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_p2_table63_seg64_it5_$TAG $P \
  --plan metric_power=2
reports/manipulator6d_refine/rows_run.sh $SRC runs/m6d_refine/hinge_tight_pullback_k4_legs3_batched_table63_seg64_it5_$TAG $P
