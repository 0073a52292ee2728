#!/usr/bin/env bash
# Builds the libFuzzer targets with clang-14 (+ AddressSanitizer and UBSan) and runs each for a
# bounded time on a corpus seeded from configs/ and fuzz/corpus/. Findings (crash-*, leak-*,
# timeout-*) land in build-san/findings/<target>/ and make this script fail.
# usage: scripts/fuzz.sh [SECONDS_PER_TARGET (default 20)]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
source scripts/san_build.sh
build=$SAN_BUILD
cmake --build "$build" -j "$(nproc)" --target $(cd fuzz && ls *_fuzz.cc | sed 's/\.cc$//') > /dev/null
status=0
for exe in "$build"/fuzz/*_fuzz; do
  name=$(basename "$exe")
  corpus="$build/corpus/$name"
  findings="$build/findings/$name"
  mkdir -p "$corpus" "$findings"
  seed="fuzz/corpus/${name%_fuzz}"
  echo "fuzz: $name for ${seconds}s"
  if ! "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
       -artifact_prefix="$findings/" -print_final_stats=1 "$corpus" "$seed" \
       > "$findings/log.txt" 2>&1; then
    echo "fuzz: $name FOUND A PROBLEM; see $findings/" >&2
    tail -30 "$findings/log.txt" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units" "$findings/log.txt" | sed "s/^/  $name /"
  fi
done
exit $status
