#!/usr/bin/env bash
# make demo: tune the paper's gains on the default problem (configs/tune/paper.yaml), print the
# table of the paper's gains against the tuned ones, then re-simulate the tuned config.
set -euo pipefail
BUILD=${1:-build}
BIN="$BUILD/src/app/biotrack"
OUT=runs/demo
"$BIN" tune configs/tune/paper.yaml --out "$OUT/tune"
"$BIN" simulate "$OUT/tune/tuned.yaml" --out "$OUT/tuned-circle"
