#!/usr/bin/env bash
# Joint controller + filter tuning against gains-only tuning, scored as a user would score them:
# tunes configs/tune/warehouse_gains.yaml and warehouse_joint.yaml (or takes their folders), then
# runs `biotrack simulate` of each result's scenario files on SEEDS fresh seeds (1001, 1002, ...,
# none of them a tuning seed) and scores the true tracking error by the problems' objective
# (ISE of e1 + e2 + 0.1 e3, summed over the two scenarios) and the RMS position error. Writes
# bench/results/joint_tuning.json and draws docs/figures/joint_tuning.png.
# usage: bench/joint_tuning.sh [BUILD_DIR] [SEEDS] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
seeds=${2:-16}
out=${3:-runs/joint_tuning}
bin=$build/app/biotrack
mkdir -p "$out" bench/results
for name in warehouse_gains warehouse_joint; do
  if [ ! -f "$out/$name/tuning.json" ]; then
    echo "== tune $name"
    "$bin" tune "configs/tune/$name.yaml" --out "$out/$name" -q
  fi
done
/usr/bin/python3 - "$bin" "$seeds" "$out" <<'PY'
import json, math, os, subprocess, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

binary, seeds, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
weights = {"e1": 1.0, "e2": 1.0, "e3": 0.1}  # the problems' objective
result = {"seeds": list(range(1001, 1001 + seeds)), "problems": {}}
for name in ["warehouse_gains", "warehouse_joint"]:
    scen_dir = os.path.join(out, name, "scenarios")
    costs, rms = [], []
    for seed in result["seeds"]:
        cost, sq, duration = 0.0, 0.0, 0.0
        for f in sorted(os.listdir(scen_dir)):
            run = os.path.join(out, name, "fresh", f[:-5] + "_%d" % seed)
            subprocess.run([binary, "simulate", os.path.join(scen_dir, f), "--set",
                            "seed=%d" % seed, "--out", run, "-q"], check=True)
            s = json.load(open(os.path.join(run, "summary.json")))
            ise = s["metrics"]["ise"]  # of the true errors
            cost += sum(w * ise[k] for k, w in weights.items())
            sq += ise["e1"] + ise["e2"]
            duration += s["metrics"]["samples"] * 0.01
        costs.append(cost)
        rms.append(math.sqrt(sq / duration))
    tj = json.load(open(os.path.join(out, name, "tuning.json")))
    n = len(costs)
    mean = sum(costs) / n
    sd = math.sqrt(sum((c - mean) ** 2 for c in costs) / (n - 1))
    result["problems"][name] = {
        "fresh_costs": costs, "fresh_mean": mean, "fresh_standard_error": sd / math.sqrt(n),
        "rms_position_error": sum(rms) / n, "tuning_seeds_cost": tj["final_cost"],
        "initial_cost": tj["initial_cost"], "feasible": tj["feasible"],
        "parameters": {k: v["final"] for k, v in tj["parameters"].items()}}
g, j = result["problems"]["warehouse_gains"], result["problems"]["warehouse_joint"]
result["ratio_joint_to_gains"] = j["fresh_mean"] / g["fresh_mean"]
json.dump(result, open("bench/results/joint_tuning.json", "w"), indent=2)
for name, r in result["problems"].items():
    print("%-16s fresh-seed cost %.4g +- %.2g (tuning seeds %.4g), RMS position error %.2f cm"
          % (name, r["fresh_mean"], r["fresh_standard_error"], r["tuning_seeds_cost"],
             100 * r["rms_position_error"]))
print("joint / gains-only on fresh seeds: %.2fx" % result["ratio_joint_to_gains"])

fig, ax = plt.subplots(figsize=(7, 3.6))
x = list(range(1, seeds + 1))
ax.plot(x, g["fresh_costs"], "o-", label="gains only (7 gains)")
ax.plot(x, j["fresh_costs"], "s-", label="gains + filter covariance scales (9)")
ax.set_yscale("log")
ax.set_xlabel("fresh noise seed (none used in tuning)")
ax.set_ylabel("true-error cost (ISE e1 + e2 + 0.1 e3)")
ax.set_title("Warehouse robot, datasheet filters: joint tuning %.2fx gains-only"
             % result["ratio_joint_to_gains"], fontsize=10)
ax.legend(fontsize=8)
ax.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig("docs/figures/joint_tuning.png", dpi=110)
PY
