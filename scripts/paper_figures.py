#!/usr/bin/env python3
"""Draws the paper's figures for the README from biotrack runs of configs/paper/*.yaml.

    python3 scripts/paper_figures.py [--biotrack build/app/biotrack] [--out docs/figures]
                                     [--runs runs/paper-figures]

  speed_jump.png    step path (docs/theory.md 6.1, Fig. 3-4): v_r and w_r of BB+BSMC against CB+SMC on the
                    path as the paper's text states it (variant C, the configs' own), and CB+SMC on its
                    printed x = 11 + t (variant A, dashed): CB's speed command jumps at t = 0, and at
                    the path switch (t = 8 s) only under A; BB's does not.
  paths_torques.png step path and circle (Fig. 3-6): the path each method drives over the reference, and
                    the left-wheel torque, CB+SMC against BB+BSMC on one axis each (continuous, analytic
                    derivatives both: like for like, claim C16's setting).
  disturbance.png   circle under a disturbance (docs/theory.md 6.3, Fig. 7): position error of CB+SMC,
                    BB+SMC and BB+BSMC (A = 8 and 2) under (0.5 sin t, 0.5 cos t) (claims C17-C18).
  torque_noise.png  noisy line (docs/theory.md 6.4, Fig. 8-9): wheel torque of CB+SMC against BB+BSMC
                    under the same measurement and process noise (claim C8).
  kf_vs_asif.png    noisy line with the 4 s pose-model and 12 s velocity-model faults (docs/theory.md 5.9,
                    6.5): estimation errors of KF+UKF against ASIF+AESIF (Tables 1-2). Skipped
                    when the build's filters are pass-through (estimates equal measurements).
Each figure's numbers come from the runs' summary.json; the runs stay in --runs.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as e:
    sys.exit("paper_figures: needs matplotlib and numpy for python3 (apt-get install python3-matplotlib): %s" % e)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import biotrack_report as br  # noqa: E402  (same styling and CSV reader)

BB = "#1f77b4"
CB = "#d62728"

FAULTS = ("faults=[{at: 4.0, model: pose, kind: state_scale, factors: [1.5, 1.5, 1.2]}, "
          "{at: 12.0, model: velocity, kind: state_scale, factors: [1.5, 1.5]}]")


def save(fig, out, name):
    """Writes the figure as out/name and closes it; returns the path."""
    fig.tight_layout()
    path = os.path.join(out, name)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path


def run(biotrack, config, out, sets=()):
    cmd = [biotrack, "simulate", os.path.join(ROOT, "configs", "paper", config), "--out", out, "-q"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.exit("paper_figures: %s failed (exit %d):\n%s" % (" ".join(cmd), r.returncode, r.stdout))
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    return br.read_csv(os.path.join(out, "trajectory.csv")), summary


def speed_jump(biotrack, runs, out):
    bb, sbb = run(biotrack, "step_path_bb_bsmc.yaml", os.path.join(runs, "step_bb"))
    cb, scb = run(biotrack, "step_path_cb_smc.yaml", os.path.join(runs, "step_cb"))
    cba, scba = run(biotrack, "step_path_cb_smc.yaml", os.path.join(runs, "step_cb_variant_a"),
                    ["reference.variant=A"])
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for ax, col, name, unit in ((axes[0], "vr", "v_r", "m/s"), (axes[1], "wr", "ω_r", "rad/s")):
        for tr, s, color, style, label in ((cba, scba, CB, "--", "CB + SMC, variant A"),
                                           (cb, scb, CB, "-", "CB + SMC"),
                                           (bb, sbb, BB, "-", "BB + BSMC")):
            jump = s["metrics"]["max_step"][col]
            ax.plot(tr["t"], tr[col], color=color, linestyle=style, linewidth=1.0 if style == "--" else 1.5,
                    label="%s (largest jump %.3g %s, max |%s| %.3g)" % (
                        label, jump, unit, name, s["metrics"]["max_abs"][col]))
        ax.axvline(8.0, color="#777777", linestyle=":", linewidth=1.2)
        ax.set_ylabel("%s [%s]" % (name, unit))
        ax.legend(loc="upper right")
    axes[0].text(7.85, axes[0].get_ylim()[1] * 0.6, "path switch\nat t = 8 s", fontsize=10, color="#555555",
                 ha="right")
    axes[0].set_title("Step path: the kinematic law's speed command, CB against BB (error (0, 1) at 8 s, variant C)\n"
                      "CB starts at v_r(0) = k1·e1 + v_d = 5 m/s; its speed jumps at the switch only on the printed "
                      "x = 11 + t (A); BB stays bounded by k1·B1 + v_d")
    axes[1].set_xlabel("t [s]")
    return save(fig, out, "speed_jump.png"), {"CB": scb["metrics"], "CB variant A": scba["metrics"], "BB": sbb["metrics"]}


def paths_torques(biotrack, runs, out):
    # Like for like: the shipped CB step-path config is sampled with backward differences (its
    # 8 s spike), so both pairs run continuous with analytic derivatives here.
    like = ["simulation.mode=continuous", "simulation.reference_derivative=analytic"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    stats = {}
    for row, (name, bb_cfg, cb_cfg) in enumerate((("step path", "step_path_bb_bsmc.yaml", "step_path_cb_smc.yaml"),
                                                   ("circle", "circle_bb_bsmc.yaml", "circle_cb_smc.yaml"))):
        bb, sbb = run(biotrack, bb_cfg, os.path.join(runs, "paths_bb_%d" % row))
        cb, scb = run(biotrack, cb_cfg, os.path.join(runs, "paths_cb_%d" % row), like)
        ax = axes[row][0]
        ref_x, ref_y = np.array(bb["xd"], dtype=float), np.array(bb["yd"], dtype=float)
        if row == 0:  # the reference jumps at 8 s: no line across the jump
            jump = np.argmax(bb["t"] >= 8.0 - 1e-9)
            ref_x[jump] = ref_y[jump] = np.nan
        ax.plot(ref_x, ref_y, color="black", linestyle=":", linewidth=1.8, label="reference", zorder=3)
        for tr, s, color, label in ((cb, scb, CB, "CB + SMC"), (bb, sbb, BB, "BB + BSMC")):
            ax.plot(tr["x"], tr["y"], color=color, linewidth=1.4, label=label)
        if row == 1:
            ax.set_aspect("equal", adjustable="datalim")
        ax.set_title("%s: the path driven" % name.capitalize())
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.legend(loc="best", fontsize=9)
        ax = axes[row][1]
        for tr, s, color, label in ((cb, scb, CB, "CB + SMC"), (bb, sbb, BB, "BB + BSMC")):
            peak = max(s["metrics"]["max_abs"]["tau_l"], s["metrics"]["max_abs"]["tau_r"])
            ax.plot(tr["t"], tr["tau_l"], color=color, linewidth=1.2,
                    label="%s (τ_L(0) = %.3g, largest |τ| %.3g N m)" % (label, tr["tau_l"][0], peak))
            stats["%s %s" % (name, label)] = {"tau_l_0": float(tr["tau_l"][0]), "max_abs_tau": peak}
        ax.set_title("%s: left-wheel torque (continuous, analytic derivatives both)" % name.capitalize())
        ax.set_xlabel("t [s]")
        ax.set_ylabel("τ_L [N m]")
        ax.legend(loc="upper right", fontsize=9)
    return save(fig, out, "paths_torques.png"), stats


def disturbance(biotrack, runs, out):
    bsmc_sets = ["controller.dynamic.law=smc", "controller.dynamic.C4=2", "controller.dynamic.C5=2",
                 "controller.dynamic.phi4=1", "controller.dynamic.phi5=1"]
    cases = (("disturbance_circle_cb_smc.yaml", [], CB, "-", "CB + SMC"),
             ("disturbance_circle_bb_bsmc.yaml", bsmc_sets, "#ff7f0e", "-", "BB + SMC"),
             ("disturbance_circle_bb_bsmc.yaml", [], BB, "-", "BB + BSMC (A = 8)"),
             ("disturbance_circle_bb_bsmc.yaml",
              ["controller.dynamic.neuron4.A=2", "controller.dynamic.neuron5.A=2"], BB, "--", "BB + BSMC, A = 2"))
    fig, ax = plt.subplots(1, 1, figsize=(10, 5))
    stats = {}
    for i, (config, sets, color, style, label) in enumerate(cases):
        tr, _ = run(biotrack, config, os.path.join(runs, "disturbance_%d" % i), sets)
        err = np.hypot(tr["e1"], tr["e2"])
        steady = float(np.max(err[tr["t"] >= 15.0 - 1e-9]))
        stats[label] = steady
        ax.plot(tr["t"], err, color=color, linestyle=style, linewidth=1.4,
                label="%s (largest over t ≥ 15 s: %.3g m)" % (label, steady))
    ax.axvspan(15.0, 20.0, color="#dddddd", alpha=0.6, linewidth=0)
    ax.text(15.1, ax.get_ylim()[1] * 0.92, "steady state\n(last quarter)", fontsize=9, color="#555555")
    ax.set_title("Circle under the disturbance (0.5 sin t, 0.5 cos t) m/s², rad/s² (Fig. 7; the paper gives no form)\n"
                 "BSMC's steady error is the largest, the opposite of the paper's claim; a smaller A lowers it (C17, C18)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("position error |(e1, e2)| [m]")
    ax.legend(loc="upper center", fontsize=9)
    return save(fig, out, "disturbance.png"), stats


def torque_noise(biotrack, runs, out):
    smc, ssmc = run(biotrack, "noisy_line_cb_smc.yaml", os.path.join(runs, "noisy_cb_smc"))
    bsmc, sbsmc = run(biotrack, "noisy_line_bb_bsmc.yaml", os.path.join(runs, "noisy_bb_bsmc"))
    fig, axes = plt.subplots(2, 1, figsize=(10, 7))
    stats = {}
    for tr, s, color, label in ((smc, ssmc, CB, "CB + SMC"), (bsmc, sbsmc, BB, "BB + BSMC")):
        t = tr["t"]
        settled = t >= 5.0
        inc = np.diff(tr["tau_l"][settled])
        stats[label] = {"std_increment_tau_l": float(np.std(inc)),
                        "torque_total_variation": s["metrics"]["torque_total_variation"]}
        lab = "%s (total variation %.3g N m, std of τ_L increments after 5 s %.3g N m)" % (
            label, s["metrics"]["torque_total_variation"], np.std(inc))
        axes[0].plot(t, tr["tau_l"], color=color, linewidth=1.0, label=lab)
        zoom = (t >= 10.0) & (t <= 12.0)
        axes[1].plot(t[zoom], tr["tau_l"][zoom], color=color, linewidth=1.2, label=label)
    axes[0].set_title("Noisy line: left-wheel torque under measurement and process noise")
    axes[0].set_xlabel("t [s]")
    axes[0].set_ylabel("τ_L [N m]")
    axes[0].legend(loc="upper right", fontsize=9)
    axes[1].set_title("Zoom: 10 s to 12 s")
    axes[1].set_xlabel("t [s]")
    axes[1].set_ylabel("τ_L [N m]")
    axes[1].legend(loc="upper right")
    return save(fig, out, "torque_noise.png"), stats


def kf_vs_asif(biotrack, runs, out):
    kf, skf = run(biotrack, "noisy_line_bb_bsmc.yaml", os.path.join(runs, "faults_kf"),
                  ["estimation.velocity_filter={type: kf}",
                   "estimation.pose_filter={type: ukf, input_uncertainty: none}", FAULTS])
    asif, sasif = run(biotrack, "noisy_line_bb_bsmc.yaml", os.path.join(runs, "faults_asif"),
                      [FAULTS])  # the config's filters: the paper's ASIF + AESIF
    if all(np.array_equal(tr["v_hat"], tr["v_meas"]) for tr in (kf, asif)):
        return None, "the filters of this build pass the measurement through; kf_vs_asif.png skipped"
    rows = (("v", "m/s"), ("omega", "rad/s"), ("x", "m"))
    fig, axes = plt.subplots(len(rows), 1, figsize=(10, 8.5), sharex=True)
    for ax, (state, unit) in zip(axes, rows):
        for tr, s, color, label in ((kf, skf, CB, "KF + UKF"), (asif, sasif, BB, "ASIF + AESIF")):
            ax.plot(tr["t"], tr[state + "_hat"] - tr[state], color=color, linewidth=1.0,
                    label="%s (RMSE %.3g %s)" % (label, s["rmse"][state], unit))
        for t_f, what in ((4.0, "pose-model fault"), (12.0, "velocity-model fault")):
            ax.axvline(t_f, color="black", linestyle="--", linewidth=1.0)
        ax.set_ylabel("%s error [%s]" % (state, unit))
        ax.legend(loc="upper left", fontsize=9)
    axes[0].text(4.1, axes[0].get_ylim()[1] * 0.8, "pose fault", fontsize=9)
    axes[0].text(12.1, axes[0].get_ylim()[1] * 0.8, "velocity fault", fontsize=9)
    axes[0].set_title("Estimation under model faults (4 s pose, 12 s velocity): estimate − truth")
    axes[-1].set_xlabel("t [s]")
    return save(fig, out, "kf_vs_asif.png"), {"KF": skf["rmse"], "ASIF": sasif["rmse"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    default_bin = os.path.join(ROOT, "build", "app", "biotrack")
    ap.add_argument("--biotrack", default=default_bin if os.path.exists(default_bin) else shutil.which("biotrack"),
                    help="the biotrack command (default build/app/biotrack, else on PATH)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "figures"))
    ap.add_argument("--runs", default=os.path.join(ROOT, "runs", "paper-figures"))
    args = ap.parse_args()
    if not args.biotrack:
        sys.exit("paper_figures: no biotrack command found; build it or pass --biotrack")
    os.makedirs(args.out, exist_ok=True)
    for fn in (speed_jump, paths_torques, disturbance, torque_noise, kf_vs_asif):
        path, info = fn(args.biotrack, args.runs, args.out)
        if path:
            print("wrote %s" % path)
            print("  " + json.dumps(info, default=float)[:600])
        else:
            print("note: %s" % info)


if __name__ == "__main__":
    main()
