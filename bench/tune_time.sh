#!/usr/bin/env bash
# Whole-command time of `biotrack tune` on every shipped problem (configs/tune/*.yaml), median of
# RUNS runs, and with a baseline (another build's binary and its source tree, whose own
# configs/tune/NAME.yaml it tunes) the paired ratio run by run, median of the ratios: what the
# README's tuning-time figures are.
# usage: bench/tune_time.sh [BUILD_DIR] [RUNS] [BASELINE_BINARY BASELINE_SOURCE_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-5}
base_bin=${3:-}
base_src=${4:-}
/usr/bin/python3 - "$build/app/biotrack" "$runs" "$base_bin" "$base_src" <<'PY'
import glob, os, statistics, subprocess, sys, tempfile, time
binary, runs, base_bin, base_src = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
out = tempfile.mkdtemp(prefix="biotrack-tune-time-")

def run(cmd):
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start

print("| problem | tune [s] | baseline [s] | ratio |")
print("|---|---|---|---|")
for problem in sorted(glob.glob("configs/tune/*.yaml")):
    name = os.path.basename(problem)[:-5]
    a_cmd = [binary, "tune", problem, "--out", os.path.join(out, "a_" + name)]
    b_problem = os.path.join(base_src, "configs", "tune", name + ".yaml") if base_bin else ""
    have_b = bool(base_bin) and os.path.exists(b_problem)
    b_cmd = [base_bin, "tune", b_problem, "--out", os.path.join(out, "b_" + name)]
    run(a_cmd)  # warm-up (file cache)
    if have_b:
        run(b_cmd)
    a, b, ratios = [], [], []
    for _ in range(runs):
        a.append(run(a_cmd))
        if have_b:
            b.append(run(b_cmd))
            ratios.append(a[-1] / b[-1])
    med = statistics.median
    print("| %s | %.3f | %s | %s |" % (name, med(a), "%.3f" % med(b) if b else "-",
                                      "%.2fx" % med(ratios) if ratios else "-"))
PY
