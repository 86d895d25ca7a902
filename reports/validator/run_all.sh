#!/usr/bin/env bash
# Runs the validator (python -m analysis.horizon CKPT --json) on every checkpoint, one at a time.
#
#   reports/validator/run_all.sh [VALIDATOR_DIR]
#
# VALIDATOR_DIR: a directory holding analysis/ and lorentz/ (e.g. a `git archive` snapshot of one
# commit, with a symlink runs -> <repo>/runs) to run that version of the validator instead of the
# working tree; default the repository root.  Skips a checkpoint whose JSON exists and is newer
# than VALIDATOR_DIR/analysis/validate.py (resume).  A failing run: its last stderr line goes to
# reports/validator/errors.log (with the command) and the loop continues.
repo=$(cd "$(dirname "$0")/../.." && pwd)
src=${1:-$repo}
. "$repo/.venv/bin/activate"
out=$repo/reports/validator
mkdir -p "$out/logs"
cd "$src" || exit 1
echo "validator: $src ($(git -C "$repo" rev-parse HEAD) at repo HEAD; python $(python -c 'import analysis.horizon as h; print(h.__file__)'))"
run() {  # group ckpt
  local group=$1 ckpt=$2 tag json
  tag=$(basename "$(dirname "$ckpt")")
  json=$out/$group/$tag.json
  mkdir -p "$out/$group"
  if [[ ! -f $ckpt ]]; then echo "$group/$tag: missing $ckpt" | tee -a "$out/errors.log"; return; fi
  if [[ -f $json && $json -nt analysis/validate.py ]]; then echo "skip $group/$tag"; return; fi
  local cmd="python -m analysis.horizon $ckpt --json $json"
  /usr/bin/time -f "%e s %M KB" $cmd > "$out/logs/${group}_$tag.out" 2> "$out/logs/${group}_$tag.err"
  local rc=$?
  echo "$group/$tag rc=$rc $(tail -1 "$out/logs/${group}_$tag.err")"
  if [[ $rc != 0 ]]; then
    rm -f "$json"
    echo "$cmd -> rc=$rc: $(grep -v ' s .* KB$' "$out/logs/${group}_$tag.err" | tail -1)" >> "$out/errors.log"
  fi
}
for c in runs/main/btz3d_s{0,1,2} runs/main/btz3d_static_s{0,1,2} runs/main/sch4d_s0 runs/main/sch4d_static_s0; do run main $c/ckpt.pt; done
for g in decay decay_static; do
  for w in 0.08 0.04 0.02 0.01; do for r in 0.35 0.2 0.1; do run $g runs/$g/w${w}_rtr${r}_s0/ckpt.pt; done; done
done
for d in $(ls -d runs/4d_lc/Lc*_s0 | sort -V); do run 4d_lc $d/ckpt.pt; done
