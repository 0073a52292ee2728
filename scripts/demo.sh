#!/usr/bin/env bash
# The README's first command (`make demo`, after set-up and build): tune the paper's gains on the
# default problem (configs/tune/paper.yaml), print the paper's gains against the tuned ones (the
# tuner's table: cost, maxima, margins), verify the tuned config against the problem's
# disturbance bound, and re-simulate it. Everything lands in runs/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bin="$build/app/biotrack"
out=runs/demo
rm -rf "$out"
"$bin" tune configs/tune/paper.yaml --out "$out/tune"
echo
echo "== verification of the tuned gains (disturbance bound of the problem: 1 m/s^2, 1 rad/s^2)"
status=0
"$bin" verify "$out/tune/tuned.yaml" --disturbance-bound 1,1 --out "$out/verify" || status=$?
echo
"$bin" simulate "$out/tune/tuned.yaml" --out "$out/tuned-circle"
echo "results in $out/ (tune/tuned.yaml, tune/tuning.json, verify/verify.json, tuned-circle/)"
exit $status
