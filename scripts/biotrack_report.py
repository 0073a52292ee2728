#!/usr/bin/env python3
"""biotrack report: PNG figures and one self-contained HTML page for a run directory.

Run by `biotrack report DIR` (which finds a python3 with matplotlib); also usable directly:
    python3 biotrack_report.py DIR [--out OUT] [--quiet]
Reads what is present, skips what is absent:
    simulate:  trajectory.csv, summary.json, config.resolved.yaml (fault times)
    tune:      history.csv, tuning.json
    verify:    verify.json
    campaign:  campaign.csv (or part-*.csv), summary.json
    fit-model: model_fit.csv, model.yaml
Writes OUT/*.png and OUT/report.html (images embedded as base64, so the page is one file).
Exit codes: 0 ok, 1 bad input (no run files, an unreadable file, matplotlib missing).
"""

import argparse
import base64
import csv
import glob
import html
import json
import math
import os
import re
import sys


def fail(message):
    print("biotrack report: error: " + message, file=sys.stderr)
    sys.exit(1)


try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as e:  # pragma: no cover - depends on the machine
    fail("needs matplotlib and numpy for python3 (Debian: apt-get install python3-matplotlib): %s" % e)

plt.rcParams.update({
    "figure.dpi": 110,
    "savefig.dpi": 110,
    "font.size": 11,
    "axes.titlesize": 12,
    "axes.labelsize": 11,
    "legend.fontsize": 10,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "lines.linewidth": 1.6,
})

REF = "#444444"  # reference / commanded: dark gray, dashed
ACT = "#1f77b4"  # actual: blue
CMD = "#ff7f0e"  # commanded by the kinematic law: orange
EST = "#2ca02c"  # estimate: green
MEAS = "#bbbbbb"  # measurement: light gray
FAULT = "#d62728"  # fault times: red


# ------------------------------------------------------------------------------------------------
# Reading


def read_csv(path):
    """Columns of a CSV with a header row: numeric columns as float arrays, others as lists."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        fail("%s: cannot be read: %s" % (path, e))
    except (UnicodeDecodeError, csv.Error) as e:
        fail("%s: binary data or not a CSV text file: %s" % (path, e))
    if not rows:
        fail("%s: empty; expected a header row" % path)
    header = [h.strip() for h in rows[0]]
    data = rows[1:]
    for i, r in enumerate(data):
        if len(r) != len(header):
            fail("%s:%d: expected %d columns (as the header), found %d" % (path, i + 2, len(header), len(r)))
    cols = {}
    for j, name in enumerate(header):
        values = [r[j] for r in data]
        try:
            cols[name] = np.array([float(v) for v in values], dtype=float)
        except ValueError:
            cols[name] = values
    return cols


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        fail("%s: cannot be read: %s" % (path, e))
    except ValueError as e:
        fail("%s: not valid JSON: %s" % (path, e))


def read_faults(run_dir):
    """[(time, model)] of the faults in the run's resolved config, if any."""
    for name in ("config.resolved.yaml", "tuned.yaml"):
        path = os.path.join(run_dir, name)
        if not os.path.isfile(path):
            continue
        try:
            import yaml  # python3-yaml; optional

            with open(path) as f:
                config = yaml.safe_load(f) or {}
            faults = config.get("faults") or []
            return [(float(x.get("at", 0.0)), str(x.get("model", ""))) for x in faults if isinstance(x, dict)]
        except ImportError:
            text = open(path).read()
            return [(float(m.group(1)), m.group(2) or "") for m in
                    re.finditer(r"at:\s*([-+0-9.eE]+)(?:,\s*model:\s*(\w+))?", text)]
        except Exception:  # an unreadable config only loses the fault marks
            return []
    return []


def fmt(x):
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, (int,)) and not isinstance(x, bool):
        return str(x)
    if isinstance(x, float):
        if math.isnan(x) or math.isinf(x):
            return str(x)
        return "%.4g" % x
    if x is None:
        return "—"
    return str(x)


def flatten(prefix, obj, out):
    if isinstance(obj, dict):
        for k, v in obj.items():
            flatten(prefix + "." + k if prefix else k, v, out)
    elif isinstance(obj, list) and obj and all(not isinstance(v, (dict, list)) for v in obj):
        out.append((prefix, ", ".join(fmt(v) for v in obj)))
    elif not isinstance(obj, list):
        out.append((prefix, fmt(obj)))
    return out


# ------------------------------------------------------------------------------------------------
# Figures


class Report:
    def __init__(self, run_dir, out_dir):
        self.run_dir = run_dir
        self.out_dir = out_dir
        self.figures = []  # (file, title, caption)
        self.tables = []  # (title, [(key, value)])
        self.notes = []

    def save(self, fig, name, title, caption):
        path = os.path.join(self.out_dir, name)
        fig.savefig(path, bbox_inches="tight")
        plt.close(fig)
        self.figures.append((name, title, caption))


def mark_faults(ax, faults, label=True):
    for i, (t, model) in enumerate(faults):
        ax.axvline(t, color=FAULT, linestyle="--", linewidth=1.2,
                   label=("fault at %g s (%s model)" % (t, model)) if label else None)


def annotate_jump(ax, t, y, name, unit):
    """Marks the largest sample-to-sample change of y."""
    if len(y) < 2:
        return
    d = np.abs(np.diff(y))
    k = int(np.argmax(d))
    if d[k] <= 0:
        return
    ax.annotate("largest jump %s = %.3g %s\nat t = %.2f s" % (name, d[k], unit, t[k + 1]),
                xy=(t[k + 1], y[k + 1]), xytext=(0.55, 0.85), textcoords="axes fraction",
                arrowprops=dict(arrowstyle="->", color="black", lw=1.0), fontsize=10,
                bbox=dict(boxstyle="round", fc="white", ec="#999999", alpha=0.9))


def simulate_figures(rep, tr, summary, faults):
    t = tr["t"]
    status = summary.get("status", "?") if summary else "?"

    # Path against the reference.
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    ax.plot(tr["xd"], tr["yd"], color=REF, linestyle="--", label="reference (x_d, y_d)")
    ax.plot(tr["x"], tr["y"], color=ACT, label="robot (x, y)")
    if "x_hat" in tr:
        ax.plot(tr["x_hat"], tr["y_hat"], color=EST, linestyle=":", label="estimate (x̂, ŷ)")
    ax.plot(tr["x"][0], tr["y"][0], "o", color=ACT, markersize=8, label="robot start")
    ax.plot(tr["xd"][0], tr["yd"][0], "s", color=REF, markersize=7, label="reference start")
    ax.plot(tr["x"][-1], tr["y"][-1], "x", color=ACT, markersize=9, mew=2, label="robot at t = %.3g s" % t[-1])
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fe = (summary or {}).get("metrics", {}).get("final_error", {})
    extra = ""
    if fe:
        extra = "\nfinal error e1 = %.3g m, e2 = %.3g m, e3 = %.3g rad" % (fe.get("e1", 0), fe.get("e2", 0), fe.get("e3", 0))
    ax.set_title("Path against the reference (status: %s)%s" % (status, extra))
    ax.legend(loc="best")
    rep.save(fig, "path.png", "Path", "The robot's path (blue) against the reference (dashed).")

    # Velocities: commanded v_r, w_r against the actual v, omega.
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for ax, cmd, act, hat, name, unit in ((axes[0], "vr", "v", "v_hat", "v", "m/s"),
                                          (axes[1], "wr", "omega", "omega_hat", "ω", "rad/s")):
        ax.plot(t, tr[cmd], color=CMD, label="%s_r (kinematic law's command)" % name)
        ax.plot(t, tr[act], color=ACT, linestyle="--", label="%s (robot)" % name)
        if hat in tr:
            ax.plot(t, tr[hat], color=EST, linewidth=0.8, alpha=0.8, label="%s estimate" % name)
        annotate_jump(ax, t, tr[cmd], "Δ%s_r" % name, unit)
        ax.set_ylabel("%s [%s]" % (name, unit))
        ax.legend(loc="lower right")
    axes[0].set_title("Commanded and actual velocities")
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    rep.save(fig, "velocities.png", "Velocities",
             "The kinematic law's commands v_r, ω_r (orange) and the robot's v, ω (dashed); the box "
             "marks the largest sample-to-sample jump of the command.")

    # Wheel torques.
    fig, ax = plt.subplots(figsize=(10, 4.5))
    ax.plot(t, tr["tau_l"], color="#9467bd", label="τ_L (left wheel)")
    ax.plot(t, tr["tau_r"], color="#8c564b", label="τ_R (right wheel)", alpha=0.85)
    m = (summary or {}).get("metrics", {})
    title = "Wheel torques"
    if m:
        title += "  (max |τ| = %.3g N m, total variation = %.3g N m)" % (
            max(m.get("max_abs", {}).get("tau_l", 0), m.get("max_abs", {}).get("tau_r", 0)),
            m.get("torque_total_variation", 0))
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("τ [N m]")
    # A spike at one sample would squash the rest: clip the view to the 0.5-99.5 % range when
    # the extremes are far outside it, and say so.
    both = np.concatenate([tr["tau_l"], tr["tau_r"]])
    lo, hi = np.percentile(both, [0.5, 99.5])
    span = hi - lo
    if span > 0 and (both.max() > hi + 3 * span or both.min() < lo - 3 * span):
        ax.set_ylim(lo - 0.5 * span, hi + 0.5 * span)
        ax.text(0.01, 0.02, "view clipped: peaks reach %.3g / %.3g N m" % (both.min(), both.max()),
                transform=ax.transAxes, fontsize=9, color="#555555")
    ax.legend(loc="best")
    fig.tight_layout()
    rep.save(fig, "torques.png", "Wheel torques", "Left and right wheel torques of the torque law.")

    # Tracking errors.
    fig, axes = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True)
    axes[0].plot(t, tr["e1"], label="e1 (along track)")
    axes[0].plot(t, tr["e2"], label="e2 (cross track)")
    axes[0].set_ylabel("[m]")
    axes[1].plot(t, tr["e3"], color="#2ca02c", label="e3 (heading)")
    axes[1].set_ylabel("[rad]")
    axes[2].plot(t, tr["e4"], label="e4 = v_r − v [m/s]")
    axes[2].plot(t, tr["e5"], label="e5 = ω_r − ω [rad/s]")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.axhline(0, color="black", linewidth=0.6)
        ax.legend(loc="upper right")
    ise = m.get("ise", {}) if m else {}
    axes[0].set_title("Tracking errors" + ("  (ISE e1 %.3g, e2 %.3g m² s, e3 %.3g rad² s)" % (
        ise.get("e1", 0), ise.get("e2", 0), ise.get("e3", 0)) if ise else ""))
    fig.tight_layout()
    rep.save(fig, "errors.png", "Tracking errors", "Body-frame position errors e1, e2, heading error e3 "
             "and velocity-loop errors e4, e5.")

    # Estimates against the truth.
    if "v_hat" in tr:
        rows = (("v", "v_hat", "v_meas", "m/s"), ("omega", "omega_hat", "omega_meas", "rad/s"),
                ("x", "x_hat", "x_meas", "m"), ("y", "y_hat", "y_meas", "m"),
                ("theta", "theta_hat", "theta_meas", "rad"))
        fig, axes = plt.subplots(len(rows), 1, figsize=(10, 10), sharex=True)
        rmse = (summary or {}).get("rmse", {})
        for ax, (truth, hat, meas, unit) in zip(axes, rows):
            if meas in tr:
                ax.plot(t, tr[meas] - tr[truth], color=MEAS, linewidth=0.8, label="measurement − truth")
            label = "estimate − truth"
            if truth in rmse:
                label += " (RMSE %.3g %s)" % (rmse[truth], unit)
            ax.plot(t, tr[hat] - tr[truth], color=EST, label=label)
            mark_faults(ax, faults, label=(ax is axes[0]))
            ax.axhline(0, color="black", linewidth=0.6)
            ax.set_ylabel("%s [%s]" % (truth, unit))
            ax.legend(loc="upper right", fontsize=9)
        sw = (summary or {}).get("filter_switches")
        axes[0].set_title("Estimation errors" + (" (filter switches: velocity %s, pose %s samples)" % (
            sw.get("velocity"), sw.get("pose")) if sw else "") + (
            "; red dashed: faults" if faults else ""))
        axes[-1].set_xlabel("t [s]")
        fig.tight_layout()
        rep.save(fig, "estimates.png", "Estimates against the truth",
                 "Each state's estimation error (green) and measurement error (gray); faults are "
                 "marked in red.")


def pick(cols, *names):
    for n in names:
        if n in cols:
            return n
    return None


def tune_figures(rep, hist, tuning):
    n = len(next(iter(hist.values()))) if hist else 0
    if n == 0:
        rep.notes.append("history.csv has no rows")
        return
    xcol = pick(hist, "evaluation", "eval", "iteration", "index")
    x = hist[xcol] if xcol else np.arange(1, n + 1)
    ccol = pick(hist, "cost", "objective", "f", "value")
    if ccol is None or not isinstance(hist[ccol], np.ndarray):
        rep.notes.append("history.csv has no numeric cost column (cost, objective)")
        return
    cost = hist[ccol]
    vcol = pick(hist, "violation", "max_violation", "constraint_violation")
    fcol = pick(hist, "feasible")
    feasible = np.ones(n, dtype=bool)
    if fcol is not None:
        fv = hist[fcol]
        feasible = np.array([str(v).strip().lower() in ("1", "1.0", "true") for v in fv])
    elif vcol is not None and isinstance(hist[vcol], np.ndarray):
        feasible = hist[vcol] <= 0
    best = np.full(n, np.nan)
    cur = np.inf
    for i in range(n):
        if feasible[i] and np.isfinite(cost[i]):
            cur = min(cur, cost[i])
        best[i] = cur if np.isfinite(cur) else np.nan
    nrows = 2 if vcol is not None and isinstance(hist[vcol], np.ndarray) else 1
    fig, axes = plt.subplots(nrows, 1, figsize=(10, 4.5 * nrows), sharex=True, squeeze=False)
    ax = axes[0][0]
    ax.plot(x[feasible], cost[feasible], ".", color=ACT, alpha=0.35, markersize=4, label="feasible evaluation")
    if (~feasible).any():
        ax.plot(x[~feasible], cost[~feasible], ".", color=FAULT, alpha=0.35, markersize=4, label="infeasible evaluation")
    ax.plot(x, best, color="black", linewidth=2, label="best feasible so far")
    finite = cost[np.isfinite(cost)]
    if finite.size and finite.min() > 0 and finite.max() / finite.min() > 20:
        ax.set_yscale("log")
    title = "Tuning convergence: %d evaluations" % n
    if tuning:
        if "initial_cost" in tuning and "final_cost" in tuning:
            title += ", cost %s → %s" % (fmt(tuning["initial_cost"]), fmt(tuning["final_cost"]))
    ax.set_title(title)
    ax.set_ylabel("cost")
    ax.legend(loc="upper right")
    if nrows == 2:
        ax2 = axes[1][0]
        ax2.plot(x, hist[vcol], color=FAULT, linewidth=1)
        ax2.axhline(0, color="black", linewidth=0.6)
        ax2.set_ylabel("constraint violation")
    axes[-1][0].set_xlabel("evaluation")
    fig.tight_layout()
    rep.save(fig, "convergence.png", "Tuning convergence",
             "Cost of every evaluation and the best feasible cost so far.")


def channel_bound(verify, i):
    b = verify.get("disturbance_bound")
    if isinstance(b, list) and len(b) == 2:
        return b[i]
    if isinstance(b, dict):
        return b.get(("velocity", "angular")[i], b.get(("dv", "dw")[i]))
    return None


def verify_figures(rep, verify):
    margins = verify.get("margins", {})
    tracking = verify.get("tracking_margin", {})
    channels = [("velocity", "velocity loop [m/s²]"), ("angular", "angular loop [rad/s²]")]
    if not margins and not tracking:
        rep.notes.append("verify.json has no margins")
        return
    ub = verify.get("ultimate_bound", {})
    ncols = 2 if ub else 1
    fig, axes = plt.subplots(1, ncols, figsize=(6.5 * ncols, 5), squeeze=False)
    ax = axes[0][0]
    kinds = [("analytic", "analytic margin (§4.3)", "#1f77b4"),
             ("numerical", "numerical margin (bisection)", "#ff7f0e"),
             ("tracking", "tracking margin", "#2ca02c")]
    width = 0.25
    for j, (kind, label, color) in enumerate(kinds):
        vals = []
        for ch, _ in channels:
            v = tracking.get(ch) if kind == "tracking" else margins.get(ch, {}).get(kind)
            vals.append(v if isinstance(v, (int, float)) else np.nan)
        xs = np.arange(len(channels)) + (j - 1) * width
        bars = ax.bar(xs, vals, width, label=label, color=color)
        for b, v in zip(bars, vals):
            if np.isfinite(v):
                ax.text(b.get_x() + b.get_width() / 2, v, "%.3g" % v, ha="center", va="bottom", fontsize=9)
    for i in range(len(channels)):
        b = channel_bound(verify, i)
        if isinstance(b, (int, float)):
            ax.hlines(b, i - 1.6 * width, i + 1.6 * width, colors=FAULT, linestyles="--", linewidth=2,
                      label="disturbance bound" if i == 0 else None)
    ax.set_xticks(np.arange(len(channels)))
    ax.set_xticklabels([c[1] for c in channels])
    top = ax.get_ylim()[1]
    ax.set_ylim(0, top * 1.45)  # room for the legend above the bars
    ax.set_ylabel("largest constant disturbance")
    ax.set_title("Margins against the disturbance bound (verdict: %s)" % verify.get("verdict", "?"))
    ax.legend(loc="upper center", fontsize=9, ncol=2)
    if ub:
        ax = axes[0][1]
        names = [k for k in ub.keys() if isinstance(ub[k], dict)]
        pred = [ub[k].get("predicted", np.nan) for k in names]
        meas = [ub[k].get("measured", np.nan) for k in names]
        xs = np.arange(len(names))
        ax.bar(xs - 0.18, pred, 0.36, label="predicted A δ / (k B − δ)")
        ax.bar(xs + 0.18, meas, 0.36, label="measured in simulation")
        ax.set_xticks(xs)
        ax.set_xticklabels(names)
        ax.set_ylabel("settled |velocity error|")
        ax.set_title("Ultimate bound under the disturbance bound")
        ax.set_ylim(0, ax.get_ylim()[1] * 1.3)
        ax.legend(loc="upper center", fontsize=9, ncol=2)
    fig.tight_layout()
    rep.save(fig, "margins.png", "Margins", "The dynamic loop's analytic and numerical margins and "
             "the whole loop's tracking margin, against the disturbance bound (red dashed).")


def campaign_figures(rep, camp):
    status = camp.get("status")
    metric_cols = [c for c in camp if isinstance(camp[c], np.ndarray)
                   and c not in ("sample", "seed") and not c.startswith(("robot.", "disturbance.", "controller.",
                                                                         "reference.", "initial_state.", "noise."))]
    preferred = [c for c in metric_cols if c.startswith(("ise", "max_abs.tau", "torque_total", "final_error", "rmse"))]
    shown = (preferred or metric_cols)[:6]
    if not shown:
        rep.notes.append("campaign.csv has no numeric metric columns")
        return
    ncols = 3 if len(shown) > 2 else len(shown)
    nrows = int(math.ceil(len(shown) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.2 * ncols, 3.6 * nrows), squeeze=False)
    for ax, c in zip(axes.flat, shown):
        v = camp[c][np.isfinite(camp[c])]
        ax.hist(v, bins=min(30, max(5, int(np.sqrt(max(len(v), 1))))), color=ACT, alpha=0.8)
        if len(v):
            ax.axvline(np.median(v), color="black", linestyle="--", label="median %.3g" % np.median(v))
            ax.axvline(v.max(), color=FAULT, linestyle=":", label="worst %.3g" % v.max())
            ax.legend(fontsize=8)
        ax.set_title(c, fontsize=10)
    for ax in list(axes.flat)[len(shown):]:
        ax.axis("off")
    n = len(camp[shown[0]])
    failed = sum(1 for s in status if s != "ok") if isinstance(status, list) else 0
    fig.suptitle("Campaign: %d samples, %d not ok" % (n, failed))
    fig.tight_layout()
    rep.save(fig, "campaign.png", "Campaign", "Distribution of the campaign's metrics over the samples.")


def fit_model_figures(rep, fit):
    """fit-model: measured against one-step predicted velocities, and the innovations' whiteness."""
    t = fit["t"]
    window = t <= t[0] + 10.0  # the first 10 s: a whole long log is a solid band
    fig, axes = plt.subplots(2, 2, figsize=(13, 7), gridspec_kw={"width_ratios": [2.2, 1]})
    for row, (ch, unit) in enumerate((("v", "m/s"), ("omega", "rad/s"))):
        z, p, sd = fit[ch + "_meas"], fit[ch + "_pred"], fit[ch + "_pred_sd"]
        ax = axes[row][0]
        ax.plot(t[window], z[window], ".", color=MEAS, markersize=3, label="measured " + ch)
        ax.plot(t[window], p[window], color=ACT, label="predicted (one step, fitted model)")
        ax.fill_between(t[window], (p - 2 * sd)[window], (p + 2 * sd)[window], color=ACT, alpha=0.15,
                        label="prediction +-2 sd")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("%s [%s]" % (ch, unit))
        ax.legend(loc="upper right", fontsize=8)
        e = ((z - p) / sd)[1:]
        e = e - e.mean()
        n = len(e)
        lags = np.arange(1, min(40, n - 1) + 1)
        c0 = float(np.dot(e, e))
        rho = np.array([np.dot(e[k:], e[:-k]) / c0 for k in lags]) if c0 > 0 else np.zeros(len(lags))
        ax = axes[row][1]
        ax.bar(lags, rho, color=ACT, width=0.7)
        band = 1.96 / math.sqrt(max(n, 1))
        ax.axhline(band, color=FAULT, linestyle="--", linewidth=1, label="+-1.96/sqrt(n)")
        ax.axhline(-band, color=FAULT, linestyle="--", linewidth=1)
        ax.set_xlabel("lag [samples]")
        ax.set_ylabel("autocorrelation")
        ax.set_title("standardised %s innovations" % ch, fontsize=10)
        ax.legend(fontsize=8)
    fig.suptitle("fit-model: measured against predicted velocities (%d samples)" % len(t))
    fig.tight_layout()
    rep.save(fig, "fit_model.png", "Measured against predicted velocities",
             "One-step predictions of the fitted model's Kalman filter over the first 10 s with their "
             "+-2 sd band, and the autocorrelation of the standardised innovations (white: inside the "
             "dashed band, as the Ljung-Box test in model.yaml checks).")


# ------------------------------------------------------------------------------------------------
# HTML


def write_html(rep, title):
    parts = ["<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
             "<title>%s</title>" % html.escape(title),
             "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
             "table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #ccc;"
             "padding:3px 8px;text-align:left}td.num{text-align:right;font-family:monospace}"
             "figure{margin:1.5em 0}img{max-width:100%;border:1px solid #eee}"
             "figcaption{color:#555}</style></head><body>",
             "<h1>%s</h1>" % html.escape(title),
             "<p>Run directory: <code>%s</code></p>" % html.escape(os.path.abspath(rep.run_dir))]
    for note in rep.notes:
        parts.append("<p><em>%s</em></p>" % html.escape(note))
    if rep.figures:
        parts.append("<p>Figures: " + ", ".join("<a href='#%s'>%s</a>" % (html.escape(f), html.escape(t))
                                               for f, t, _ in rep.figures) + "</p>")
    for name, rows in rep.tables:
        parts.append("<h2>%s</h2><table>" % html.escape(name))
        for k, v in rows:
            parts.append("<tr><th>%s</th><td class='num'>%s</td></tr>" % (html.escape(str(k)), html.escape(str(v))))
        parts.append("</table>")
    for f, t, caption in rep.figures:
        with open(os.path.join(rep.out_dir, f), "rb") as fh:
            data = base64.b64encode(fh.read()).decode("ascii")
        parts.append("<figure id='%s'><h2>%s</h2><img src='data:image/png;base64,%s' alt='%s'>"
                     "<figcaption>%s (<a href='%s'>%s</a>)</figcaption></figure>"
                     % (html.escape(f), html.escape(t), data, html.escape(f), html.escape(caption),
                        html.escape(f), html.escape(f)))
    parts.append("</body></html>")
    path = os.path.join(rep.out_dir, "report.html")
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write("\n".join(parts) + "\n")
    os.replace(tmp, path)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="run directory")
    ap.add_argument("--out", help="output folder (default DIR/report)")
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args()
    run_dir = args.dir
    if not os.path.isdir(run_dir):
        fail("%s: no such folder (expected a run directory)" % run_dir)
    out_dir = args.out or os.path.join(run_dir, "report")
    os.makedirs(out_dir, exist_ok=True)
    rep = Report(run_dir, out_dir)

    def f(name):
        p = os.path.join(run_dir, name)
        return p if os.path.isfile(p) else None

    kinds = []
    summary = read_json(f("summary.json")) if f("summary.json") else None
    if f("trajectory.csv"):
        kinds.append("simulate")
        tr = read_csv(f("trajectory.csv"))
        need = ["t", "x", "y", "xd", "yd", "vr", "wr", "v", "omega", "tau_l", "tau_r", "e1", "e2", "e3", "e4", "e5"]
        missing = [c for c in need if c not in tr or not isinstance(tr[c], np.ndarray)]
        if missing:
            fail("%s: missing numeric column(s) %s" % (f("trajectory.csv"), ", ".join(missing)))
        if len(tr["t"]) == 0:
            fail("%s: no data rows" % f("trajectory.csv"))
        simulate_figures(rep, tr, summary, read_faults(run_dir))
    if summary and "metrics" in summary:
        rows = [("status", summary.get("status", "?"))]
        if "message" in summary:
            rows.append(("message", summary["message"]))
        rows += flatten("", {k: summary[k] for k in ("metrics", "rmse", "filter_switches", "solver") if k in summary}, [])
        rep.tables.append(("Run summary (summary.json)", rows))
    for name in ("config.resolved.yaml", "tuned.yaml"):
        if f(name):
            try:
                import yaml  # python3-yaml; the table is skipped without it

                with open(f(name)) as fh:
                    config = yaml.safe_load(fh) or {}
                rows = flatten("", {k: config[k] for k in ("robot", "controller", "disturbance", "simulation",
                                                            "estimation") if k in config}, [])
                rep.tables.append(("Config (%s)" % name, rows))
            except Exception as e:  # a figure report without the config table is still useful
                rep.notes.append("%s not shown: %s" % (name, e))
            break
    tuning = read_json(f("tuning.json")) if f("tuning.json") else None
    if f("history.csv"):
        kinds.append("tune")
        tune_figures(rep, read_csv(f("history.csv")), tuning)
    if tuning:
        if "tune" not in kinds:
            kinds.append("tune")
        rows = [(k, fmt(tuning[k])) for k in ("initial_cost", "final_cost", "evaluations") if k in tuning]
        if isinstance(tuning.get("constraints"), dict):
            rows += flatten("constraints", tuning["constraints"], [])
        for k in ("parameters", "gains", "tuned"):
            if isinstance(tuning.get(k), dict):
                rows += flatten(k, tuning[k], [])
        rep.tables.append(("Tuning (tuning.json)", rows))
    if f("verify.json"):
        kinds.append("verify")
        verify = read_json(f("verify.json"))
        verify_figures(rep, verify)
        rows = [("verdict", verify.get("verdict", "?"))]
        for c in verify.get("conditions", []):
            rows.append(("%s: %s" % (c.get("id", "?"), c.get("expression", "")),
                         "%s > %s: %s%s" % (fmt(c.get("lhs")), fmt(c.get("rhs")),
                                           "holds" if c.get("holds") else "FAILS",
                                           "" if c.get("sufficient", True) else " (not sufficient)")))
        rows += flatten("margins", verify.get("margins", {}), [])
        rows += flatten("tracking_margin", verify.get("tracking_margin", {}), [])
        rows += flatten("ultimate_bound", verify.get("ultimate_bound", {}), [])
        for lyap in verify.get("lyapunov", []):
            rows.append(("lyapunov %s" % lyap.get("id", "?"), "max V̇ %s, %s violations" % (
                fmt(lyap.get("max_vdot")), fmt(lyap.get("violations")))))
        rep.tables.append(("Verification (verify.json)", rows))
    camp_path = f("campaign.csv")
    parts = sorted(glob.glob(os.path.join(run_dir, "part-*-of-*.csv")))
    if camp_path or parts:
        kinds.append("campaign")
        camp = read_csv(camp_path) if camp_path else None
        if camp is None:  # unmerged parts: put them together for the figure
            tables = [read_csv(p) for p in parts]
            camp = {}
            for k in tables[0]:
                vals = [t.get(k) for t in tables]
                if all(isinstance(v, np.ndarray) for v in vals):
                    camp[k] = np.concatenate(vals)
                else:
                    camp[k] = sum((list(v) if v is not None else [] for v in vals), [])
        campaign_figures(rep, camp)
        if summary and "metrics" not in summary:
            rep.tables.append(("Campaign summary (summary.json)", flatten("", summary, [])[:200]))
    if f("model_fit.csv"):
        kinds.append("fit-model")
        fit = read_csv(f("model_fit.csv"))
        need = ["t", "v_meas", "v_pred", "v_pred_sd", "omega_meas", "omega_pred", "omega_pred_sd"]
        missing = [c for c in need if c not in fit or not isinstance(fit[c], np.ndarray)]
        if missing:
            fail("%s: missing numeric column(s) %s" % (f("model_fit.csv"), ", ".join(missing)))
        if len(fit["t"]) < 3:
            fail("%s: expected at least 3 data rows" % f("model_fit.csv"))
        fit_model_figures(rep, fit)
        if f("model.yaml"):
            try:
                import yaml  # python3-yaml; the table is skipped without it

                with open(f("model.yaml")) as fh:
                    model = yaml.safe_load(fh) or {}
                rep.tables.append(("Identified model (model.yaml)", flatten("", {
                    k: model[k] for k in ("robot", "plant", "disturbance", "noise", "standard_errors", "fit")
                    if k in model}, [])))
            except Exception as e:  # the figure is still useful without the table
                rep.notes.append("model.yaml not shown: %s" % e)
    if not kinds:
        fail("%s: no run files found (expected trajectory.csv, summary.json, history.csv, tuning.json, "
             "verify.json, campaign.csv or model_fit.csv)" % run_dir)
    title = "biotrack %s report: %s" % (" + ".join(kinds), os.path.basename(os.path.abspath(run_dir)))
    page = write_html(rep, title)
    if not args.quiet:
        for name, _, _ in rep.figures:
            print("wrote %s" % os.path.join(out_dir, name))
        print("wrote %s" % page)


if __name__ == "__main__":
    main()
