#!/bin/bash
# Wall clock of N points of a tuning problem (bench/evaluate_points.py, fixed seed) scored by one
# `biotrack evaluate PROBLEM --params-file FILE` call against N separate `evaluate --params`
# processes, without and with --gradient, at --threads 1 (one core: the batch runs one line at a
# time, the single runs their scenarios one after the other) and at the default --threads 0
# (one per core: the batch runs that many lines at once, a single run that many scenarios).
# Each case runs ROUNDS times, alternating; prints the minimum and the median (seconds), and
# checks that the batch's output equals the concatenated single runs' byte for byte.
#   bash bench/evaluate_batch.sh [BUILD_DIR] [ROUNDS] [PROBLEM] [N]
set -euo pipefail
BUILD=${1:-build}
ROUNDS=${2:-5}
PROBLEM=${3:-configs/tune/paper.yaml}
N=${4:-40}
BIN="$BUILD/app/biotrack"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
python3 "$(dirname "$0")/evaluate_points.py" "$PROBLEM" "$N" 1 > "$TMP/points.jsonl"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)  cores: $(nproc)  points: $N"
now() { date +%s.%N; }
for r in $(seq 1 "$ROUNDS"); do
  for threads in 1 0; do
    for grad in "" "--gradient"; do
      tag="t${threads}${grad:+-grad}"
      t0=$(now)
      "$BIN" evaluate "$PROBLEM" --params-file "$TMP/points.jsonl" --threads "$threads" $grad \
        > "$TMP/batch-$tag.out"
      t1=$(now)
      : > "$TMP/single-$tag.out"
      while IFS= read -r line; do
        "$BIN" evaluate "$PROBLEM" --params "$line" --threads "$threads" $grad >> "$TMP/single-$tag.out"
      done < "$TMP/points.jsonl"
      t2=$(now)
      cmp -s "$TMP/batch-$tag.out" "$TMP/single-$tag.out" || { echo "MISMATCH $tag"; exit 1; }
      echo "$t0 $t1 $t2" | awk '{print $2 - $1, $3 - $2}' >> "$TMP/times-$tag"
    done
  done
done
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$TMP" "$N" <<'PY'
import statistics, sys
tmp, n = sys.argv[1], int(sys.argv[2])
print(f"{'case':<22}{'batch min':>10}{'median':>9}{'singles min':>13}{'median':>9}"
      f"{'per point batch/singles (ms)':>30}")
for threads in ("1", "0"):
    for grad in ("", "-grad"):
        tag = f"t{threads}{grad}"
        rows = [[float(x) for x in l.split()] for l in open(f"{tmp}/times-{tag}")]
        b = [r[0] for r in rows]
        s = [r[1] for r in rows]
        name = f"--threads {threads}" + (" --gradient" if grad else "")
        print(f"{name:<22}{min(b):>10.3f}{statistics.median(b):>9.3f}{min(s):>13.3f}"
              f"{statistics.median(s):>9.3f}{1e3 * min(b) / n:>19.2f} / {1e3 * min(s) / n:.2f}")
PY
echo "outputs identical (batch == singles) in every case"
