#!/bin/bash
# Issue 15: the 91-query suite with four refined starts (--plan via_refine=4) on the checkpoints of three five-seed
# rows: the hinge row with half tight positives (scenes24_hinge_tight_run.sh), the hinge row (scenes24_hinge_run.sh)
# and the 19-point reference (scenes24_dense_run.sh).  K = 4 chosen on the dev set (dev_run.sh: suite seed 1, 41
# queries, hinge-tight seeds 0 and 1): K = 1, 4, 8 and 4 screened (refine_screen=32) passed 77, 81, 80 and 78 of 82;
# finer refinement with K = 4 (dev_segments_run.sh) 78 (256 segments) and 79 (512).  Fixed before this run;
# training is not repeated.  (2026-12-24: the first row ran, then the other two.)
cd "$(dirname "$0")/../.." || exit 1
R=reports/manipulator6d_refine/rows_run.sh
$R runs/m6d_hinge_tight24/sweep runs/m6d_refine/hinge_tight_k4 --plan via_refine=4
$R runs/m6d_hinge24/sweep runs/m6d_refine/hinge_k4 --plan via_refine=4
$R runs/m6d_dense/sweep runs/m6d_refine/dense_k4 --plan via_refine=4
