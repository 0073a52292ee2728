#!/usr/bin/env bash
# Every shipped tuning problem (configs/tune/*.yaml) tunes to a result that `biotrack verify` and
# `biotrack export --check` pass at the problem's disturbance bound, in their default scope:
# tune exits 0 (its result passed its final phase), then verify on tuned.yaml and export --check
# on the ROS 2 file exported from it must exit 0 too.
# usage: scripts/check_shipped_problems.sh BIOTRACK_BINARY OUT_DIR
set -uo pipefail
cd "$(dirname "$0")/.."
bin=$1
out=$2
rm -rf "$out"
mkdir -p "$out"
fail=0
for problem in configs/tune/*.yaml; do
  name=$(basename "$problem" .yaml)
  dir=$out/$name
  "$bin" tune "$problem" --out "$dir" > "$out/$name.tune.log" 2>&1
  rc=$?
  if [ $rc -ne 0 ]; then
    echo "FAIL $name: tune exits $rc (see $out/$name.tune.log):"
    grep -E "verification of the result|fail \(" "$out/$name.tune.log" | head -5
    fail=1
    continue
  fi
  bound=$(/usr/bin/python3 -c "import json,sys; b=json.load(open(sys.argv[1]))['verification']['disturbance_bound']; print('%r,%r' % (b[0], b[1]))" "$dir/tuning.json")
  if ! "$bin" verify "$dir/tuned.yaml" --disturbance-bound "$bound" > "$out/$name.verify.log" 2>&1; then
    echo "FAIL $name: verify tuned.yaml --disturbance-bound $bound exits non-zero:"
    grep -E "^verdict|fail \(" "$out/$name.verify.log" | head -5
    fail=1
    continue
  fi
  if ! "$bin" export "$dir/tuned.yaml" --format ros2 --out "$dir/tracker.yaml" > /dev/null 2>&1 ||
     ! "$bin" export --check "$dir/tracker.yaml" > "$out/$name.check.log" 2>&1; then
    echo "FAIL $name: export --check of the exported tuned.yaml exits non-zero:"
    grep -E "verdict|fail \(" "$out/$name.check.log" | head -5
    fail=1
    continue
  fi
  echo "ok   $name: tune, verify and export --check pass at the bound $bound"
done
exit $fail
