#!/bin/bash
# Issue 15: the 91-query suite (the sweep's: suite seed 0) of the 24-scene seed-0 checkpoint planned with
# more via legs; the default planner's row is the sweep's own (runs/m6d_scenes24/sweep/s0/suite).
set -e
cd "$(dirname "$0")/../.."
CK=runs/m6d_scenes24/sweep/s0/ckpt.pt
run() { local name=$1; shift
  [ -f runs/m6d_legs/suite_$name/suite.json ] && return
  "${PYTHON:-python}" -m robotics suite6d $CK --out runs/m6d_legs/suite_$name --no-figures --threads 1 --quiet "$@"
  cp runs/m6d_legs/suite_$name/table.md reports/manipulator6d_legs/suite_s0_$name.md; }
run legs4 --plan via_legs=4
