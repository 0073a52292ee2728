#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (clang-14), in the
# build the fuzz targets share (build-san). Any sanitizer report fails the test that caused it.
# usage: scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/san_build.sh
cmake --build "$SAN_BUILD" -j "$(nproc)"
cd "$SAN_BUILD"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The package test (it installs and builds a consumer without sanitizers) and the README examples
# (an integration check) run in the plain build only, and so do the fitters' coverage tests: they
# repeat over 20 seeds the fits NoiseFitRecovery and ModelFit run here once each, the same code
# (a minute of this suite's time).
ctest -j "$(nproc)" --output-on-failure \
  -E 'Package\.|ReadmeExamples|NoiseFitCoverage\.|ModelFit\.StandardErrorsCoverTheTruthOver20Seeds'
