#!/usr/bin/env bash
# Runs every benchmark of the build and keeps their JSON in bench/results/, then draws the
# README's benchmark figures into docs/figures/ (Debian's python3 + matplotlib).
# usage: bench/run.sh [BUILD_DIR] [benchmark-name-regex]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
filter=${2:-.}
mkdir -p bench/results
for exe in "$build"/bench/*_bench; do
  name=$(basename "$exe")
  [[ "$name" =~ $filter ]] || continue
  echo "== $name"
  "$exe" --benchmark_out="bench/results/$name.json" --benchmark_out_format=json \
         --benchmark_min_time=0.5 | tail -n +4
done
/usr/bin/python3 bench/plot.py bench/results docs/figures
