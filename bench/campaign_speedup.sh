#!/bin/bash
# Wall-clock speedup of `biotrack campaign --threads 2` over `--threads 1` on the 240-sample
# campaign of configs/campaign/circle_spread.yaml (20 s circle runs), the command a user runs.
# The two thread counts alternate ROUNDS times so that load from other jobs hits both alike; the
# minimum of each is the least disturbed run. Also prints the CPU time (user + sys) of each run:
# equal CPU for 1 and 2 threads means the pool adds no work, whatever the wall clock shows on a
# loaded machine. Prints the load average before and after: on a shared machine the speedup is
# only as good as the cores that were free (with kernel.sched_autogroup_enabled = 1, as here, a
# busy session elsewhere takes its share whatever our thread count, so a loaded machine shows ~1x).
#   bash bench/campaign_speedup.sh [BUILD_DIR] [ROUNDS]
set -euo pipefail
BUILD=${1:-build}
ROUNDS=${2:-5}
BIN="$BUILD/app/biotrack"
CONFIG="$(dirname "$0")/../configs/campaign/circle_spread.yaml"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)  cores: $(nproc)"
TIMEFORMAT='%R %U %S'
for r in $(seq 1 "$ROUNDS"); do
  for t in 1 2; do
    rm -rf "$TMP/out"
    { time "$BIN" campaign "$CONFIG" --samples 240 --threads "$t" --out "$TMP/out" -q; } 2>> "$TMP/times-$t"
  done
done
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"
python3 - "$TMP/times-1" "$TMP/times-2" <<'PY'
import statistics, sys
def read(path):
    rows = [[float(x) for x in line.split()] for line in open(path) if line.strip()]
    return [r[0] for r in rows], [r[1] + r[2] for r in rows]
(w1, c1), (w2, c2) = read(sys.argv[1]), read(sys.argv[2])
for name, w, c in (("threads 1", w1, c1), ("threads 2", w2, c2)):
    print(f"{name}: wall " + " ".join(f"{x:.3f}" for x in w) +
          f" s (min {min(w):.3f}, median {statistics.median(w):.3f}); cpu median {statistics.median(c):.3f} s")
print(f"speedup (min / min): {min(w1) / min(w2):.2f}x   (median / median): "
      f"{statistics.median(w1) / statistics.median(w2):.2f}x")
print(f"cpu time ratio 2 threads / 1 thread (1.00 = no added work): "
      f"{statistics.median(c2) / statistics.median(c1):.2f}")
PY
