#!/bin/bash
# Issue 15: the 91-query suite run again on a five-seed row's checkpoints with other planner settings.
#   reports/manipulator6d_refine/rows_run.sh SWEEP_DIR OUT_DIR [--plan KEY=VALUE ...]
# writes OUT_DIR/s<seed>/suite/ for each SWEEP_DIR/s<seed>/ckpt.pt (seeds ${SEEDS:-0 1 2 3 4}), two suites at a time
# (WORKERS), each skipped if its suite.json exists; read them with reports/manipulator6d_seeds/summarise.py
# NAME=OUT_DIR.  Training is not repeated: the checkpoints are the sweep's.
cd "$(dirname "$0")/../.." || exit 1
SRC=$1 OUT=$2
mkdir -p "$OUT"
shift 2
PY="${PYTHON:-python}"
one() {  # seed, then the planner options
  local s=$1
  shift
  [ -f "$OUT/s$s/suite/suite.json" ] && return 0
  "$PY" -m robotics suite6d "$SRC/s$s/ckpt.pt" --out "$OUT/s$s/suite" --threads 1 --no-figures --quiet "$@" \
    > "$OUT/s$s.log" 2>&1 || echo "seed $s failed: $OUT/s$s.log"
}
running=0
for s in ${SEEDS:-0 1 2 3 4}; do
  one "$s" "$@" &
  running=$((running + 1))
  if [ "$running" -ge "${WORKERS:-2}" ]; then wait -n; running=$((running - 1)); fi
done
wait
