#!/bin/bash
# Issue 15: via candidates with more legs (planner option via_legs), on the dev set (suite seed 1:
# 1,5,5,5,5,20 scenes), with the 24-scene seed-0 checkpoint (reports/manipulator6d_seeds/scenes24_run.sh).
set -e
cd "$(dirname "$0")/../.."
CK=runs/m6d_scenes24/sweep/s0/ckpt.pt
run() { local name=$1; shift
  [ -f runs/m6d_legs/$name/suite.json ] && return
  "${PYTHON:-python}" -m robotics suite6d $CK --out runs/m6d_legs/$name --suite-seed 1 --counts 1,5,5,5,5,20 \
      --no-figures --threads 1 --quiet "$@"
  cp runs/m6d_legs/$name/table.md reports/manipulator6d_legs/dev_$name.md; }
run default
run legs3 --plan via_legs=3
run legs4 --plan via_legs=4
run legs5 --plan via_legs=5
