"""Draws the benchmark figures of the README from bench/results/*.json."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        return json.load(f)["benchmarks"]


def continuous(results, out):
    path = os.path.join(results, "continuous_loop_bench.json")
    if not os.path.exists(path):
        return
    rows = load(path)
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    families = [("BM_BiotrackCvodes/", "/0", "biotrack, CVODES Adams, atol = rtol", "o-"),
                ("BM_OdeintDopri5/", "", "Boost.Odeint dopri5, atol = rtol/100", "s--")]
    for prefix, suffix, label, style in families:
        pts = sorted((r["err"], r["cpu_time"] / 1e3) for r in rows
                     if r["name"].startswith(prefix) and r["name"].endswith(suffix))
        if pts:
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], style, label=label)
    for r in rows:
        if r["name"] == "BM_BiotrackCvodes/16/2":
            ax.loglog([r["err"]], [r["cpu_time"] / 1e3], "k*", markersize=12,
                      label="biotrack defaults (rtol 1e-8, atol 1e-10)")
    ax.set_xlabel("max relative error of the output-grid states vs rtol 1e-12 run")
    ax.set_ylabel("CPU time per 20 s run [ms]")
    ax.set_title("Paper circle, BB + BSMC, continuous loop (work-precision)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bench_continuous.png"), dpi=110)
    plt.close(fig)


def bars(results, out, name, title):
    """One horizontal bar per benchmark case: CPU time, with its unit."""
    path = os.path.join(results, name + ".json")
    if not os.path.exists(path):
        return
    rows = [r for r in load(path) if r.get("run_type", "iteration") == "iteration"]
    if not rows:
        return
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}
    labels = [r["name"].replace("BM_", "") for r in rows]
    # Benchmarks timed in wall time (".../real_time", e.g. thread pools) are plotted in wall
    # time: their cpu_time is the main thread's only.
    values = [(r["real_time"] if r["name"].endswith("real_time") else r["cpu_time"]) *
              scale.get(r.get("time_unit", "ns"), 1e-6) for r in rows]
    fig, ax = plt.subplots(figsize=(7.5, 0.45 * len(rows) + 1.4))
    ax.barh(range(len(rows)), values, color="#1f77b4")
    ax.set_yticks(range(len(rows)))
    ax.set_yticklabels(labels, fontsize=8)
    ax.invert_yaxis()
    ax.set_xscale("log")
    ax.set_xlabel("time per iteration [ms], log scale (CPU; wall for */real_time)")
    for i, v in enumerate(values):
        ax.text(v, i, " %.3g ms" % v, va="center", fontsize=8)
    ax.set_title(title)
    ax.grid(True, axis="x", which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "bench_" + name.replace("_bench", "") + ".png"), dpi=110)
    plt.close(fig)


def main():
    results, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    continuous(results, out)
    bars(results, out, "sampled_estimation_bench", "20 s sampled runs with filters in the loop")
    bars(results, out, "tuning_bench", "Tuning: evaluations and sensitivities")
    bars(results, out, "noise_fit_bench", "Noise fitting, 20 000 samples")
    bars(results, out, "model_fit_bench", "Model fitting (fit-model), 20 000 samples")
    bars(results, out, "filter_log_bench", "Filtering a log (biotrack filter), 20 000 rows")
    bars(results, out, "campaign_bench", "Monte Carlo campaign")
    bars(results, out, "throughput_bench", "Warm paths against the hand-written loop (20 s circle)")
    for name in sorted(os.listdir(results)):
        print("  results:", name)


if __name__ == "__main__":
    main()
