#!/usr/bin/env bash
# The throughput figures of the README ("What it costs"), in one run, against the loop a user
# writes by hand (bench/handwritten/paper_circle_odeint.cc: Boost.Odeint dopri5 on an inlined
# right-hand side, no biotrack):
#   1. cold: ROUNDS fresh processes of `biotrack simulate` on the paper circle (summary.json's
#      wall_seconds, the integration with its output rows and metrics) against ROUNDS fresh
#      processes of the hand-written loop (its first and only integration), and both final
#      states against an independent reference (Runge-Kutta-Fehlberg 7(8) at 1e-14 on the
#      hand-written right-hand side);
#   2. campaign: a 400-sample one-thread campaign (configs/campaign/circle_spread.yaml), whole
#      command, per sample, against 400 repetitions of the hand-written loop in one process;
#   3. gradients: `evaluate --params-file` over 40 points of configs/tune/paper.yaml with
#      --gradient against without (whole commands);
#   4. noise fits of an hour's log (360 001 rows at 10 ms, simulated first): `fit-noise` with the
#      pose and the velocity model, whole commands (the goal: within 1 s each).
# Commands alternate A B A B so that load from other jobs hits both alike; medians are printed,
# with the load average before and after (a loaded machine widens every ratio).
#   bash bench/throughput.sh [BUILD_DIR] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
ROUNDS=${2:-5}
BIN="$BUILD/app/biotrack"
HAND="$BUILD/bench/paper_circle_odeint"
for f in "$BIN" "$HAND"; do
  [ -x "$f" ] || { echo "throughput: $f not built (cmake --build $BUILD)" >&2; exit 1; }
done
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)  cores: $(nproc)"

"$HAND" --reference > "$TMP/reference.json"
for r in $(seq 1 "$ROUNDS"); do
  rm -rf "$TMP/sim"
  "$BIN" simulate configs/paper/circle_bb_bsmc.yaml --out "$TMP/sim" -q
  cp "$TMP/sim/summary.json" "$TMP/summary-$r.json"
  tail -n 1 "$TMP/sim/trajectory.csv" > "$TMP/last-$r.csv"
  head -n 1 "$TMP/sim/trajectory.csv" > "$TMP/header.csv"
  "$HAND" > "$TMP/hand-$r.json"
done

rm -rf "$TMP/camp"
TIMEFORMAT='%R'
for r in $(seq 1 3); do
  rm -rf "$TMP/camp"
  { time "$BIN" campaign configs/campaign/circle_spread.yaml --samples 400 --threads 1 \
      --out "$TMP/camp" -q; } 2>> "$TMP/campaign-times"
  { time "$HAND" --repeat 400 > /dev/null; } 2>> "$TMP/hand400-times"
done

if [ -f bench/evaluate_points.py ]; then
  /usr/bin/python3 bench/evaluate_points.py configs/tune/paper.yaml 40 > "$TMP/points.jsonl"
  for r in $(seq 1 3); do
    { time "$BIN" evaluate configs/tune/paper.yaml --params-file "$TMP/points.jsonl" \
        --threads 1 > "$TMP/plain.jsonl"; } 2>> "$TMP/eval-plain-times"
    { time "$BIN" evaluate configs/tune/paper.yaml --params-file "$TMP/points.jsonl" \
        --threads 1 --gradient > "$TMP/grad.jsonl"; } 2>> "$TMP/eval-grad-times"
  done
fi
"$BIN" simulate configs/paper/noisy_line_bb_bsmc.yaml --set simulation.duration=3600 \
  --out "$TMP/hour" -q
for r in $(seq 1 3); do
  { time "$BIN" fit-noise "$TMP/hour/pose_log.csv" --model pose -q --out "$TMP/fit-pose"; } \
    2>> "$TMP/fit-pose-times"
  { time "$BIN" fit-noise "$TMP/hour/velocity_log.csv" --model velocity \
      --config "$TMP/hour/config.resolved.yaml" -q --out "$TMP/fit-velocity"; } \
    2>> "$TMP/fit-velocity-times"
done
echo "load average after:  $(cut -d' ' -f1-3 /proc/loadavg)"

/usr/bin/python3 - "$TMP" "$ROUNDS" <<'PY'
import csv, glob, json, os, statistics, sys
tmp, rounds = sys.argv[1], int(sys.argv[2])
ref = json.load(open(os.path.join(tmp, "reference.json")))["state"]
names = ["x", "y", "theta", "v", "omega", "s1", "s2", "s4", "s5"]
header = next(csv.reader(open(os.path.join(tmp, "header.csv"))))

def err(state):  # largest |q - q_ref| / (1 + |q_ref|) over the nine final states
    return max(abs(a - b) / (1 + abs(b)) for a, b in zip(state, ref))

bt, hw, ratios = [], [], []
for r in range(1, rounds + 1):
    s = json.load(open(os.path.join(tmp, f"summary-{r}.json")))["solver"]["wall_seconds"]
    h = json.load(open(os.path.join(tmp, f"hand-{r}.json")))
    bt.append(s)
    hw.append(h["seconds"])
    ratios.append(s / h["seconds"])
last = next(csv.reader(open(os.path.join(tmp, f"last-{rounds}.csv"))))
bt_state = [float(last[header.index(n)]) for n in names]
hw_state = json.load(open(os.path.join(tmp, f"hand-{rounds}.json")))["state"]
ms = lambda v: "%.3f ms" % (v * 1e3)
print("1. cold, one run in a fresh process (%d rounds)" % rounds)
print("   biotrack simulate wall_seconds: median %s (min %s, max %s)" % (ms(statistics.median(bt)), ms(min(bt)), ms(max(bt))))
print("   hand-written integration:       median %s (min %s, max %s)" % (ms(statistics.median(hw)), ms(min(hw)), ms(max(hw))))
print("   ratio, pair by pair: median %.2fx (min %.2fx, max %.2fx)" % (statistics.median(ratios), min(ratios), max(ratios)))
print("   final-state error against RKF 7(8) at 1e-14: biotrack %.2e, hand-written %.2e" % (err(bt_state), err(hw_state)))

def times(name):
    p = os.path.join(tmp, name)
    return [float(x) for x in open(p).read().split()] if os.path.exists(p) else []

c, h = times("campaign-times"), times("hand400-times")
print("2. 400-sample one-thread campaign, whole command, per sample (3 rounds, median)")
print("   biotrack campaign: %s per sample; hand-written x400: %s per run; ratio %.2fx" % (
    ms(statistics.median(c) / 400), ms(statistics.median(h) / 400), statistics.median(c) / statistics.median(h)))
p, g = times("eval-plain-times"), times("eval-grad-times")
if p:
    print("3. evaluate --params-file, 40 points of configs/tune/paper.yaml (3 rounds, median)")
    print("   without --gradient %.3f s, with %.3f s: ratio %.2fx" % (
        statistics.median(p), statistics.median(g), statistics.median(g) / statistics.median(p)))
fp, fv = times("fit-pose-times"), times("fit-velocity-times")
print("4. fit-noise on an hour's log (360 001 rows), whole command (3 rounds, median)")
print("   pose model %.2f s, velocity model %.2f s (goal: within 1 s each)" % (
    statistics.median(fp), statistics.median(fv)))
PY
