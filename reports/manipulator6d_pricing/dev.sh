#!/bin/bash
# Issue 15: how finely the learned planner prices its via candidates, on the dev set (suite seed 1:
# 1,5,5,5,5,20 scenes), with the six-scene seed-0 checkpoint (runs/m6d_scenes/sweep/s0).
set -e
cd "$(dirname "$0")/../.."
CK=runs/m6d_scenes/sweep/s0/ckpt.pt
run() { local name=$1; shift
  [ -f runs/m6d_pricing/$name/suite.json ] && return
  "${PYTHON:-python}" -m robotics suite6d $CK --out runs/m6d_pricing/$name --suite-seed 1 --counts 1,5,5,5,5,20 \
      --no-figures --threads 1 --quiet "$@"; }
run default
run pieces32 --plan via_pieces=32
run pieces32_via2048 --plan via_pieces=32 --plan via=2048
