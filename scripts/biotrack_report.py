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
Writes OUT/*.png and OUT/report.html (images embedded as base64, so the page is one file);
every file is written to a temporary name and renamed, so a full disk never leaves a truncated
figure. With --biotrack BINARY the tune page simulates each scenario at the base and the tuned
gains (`biotrack report` passes itself).
Exit codes: 0 ok, 1 bad input (no run files, an unreadable file or one of the wrong shape, an
unwritable --out, matplotlib missing). Errors are one-line messages, never tracebacks.
"""

import argparse
import base64
import csv
import glob
import html
import json
import math
import os
import subprocess
import sys
import tempfile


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


def read_json(path, expect=dict):
    try:
        with open(path) as f:
            data = json.load(f)
    except OSError as e:
        fail("%s: cannot be read: %s" % (path, e))
    except ValueError as e:
        fail("%s: not valid JSON: %s" % (path, e))
    if expect is not None and not isinstance(data, expect):
        fail("%s: expected a JSON object, found %s" % (path, type(data).__name__.replace("dict", "an object")
                                                        .replace("list", "a list")))
    return data


def type_name(x):
    if x is None:
        return "null"
    if isinstance(x, bool):
        return "a boolean (%s)" % json.dumps(x)
    if isinstance(x, (int, float)):
        return "a number (%s)" % fmt(x)
    if isinstance(x, str):
        return "a string (%s)" % json.dumps(x[:40])
    return "a list" if isinstance(x, list) else "an object"


# What the report reads of verify.json, key by key: the type each must have when present.
VERIFY_SHAPE = {"verdict": (str, "a string"), "scope": (str, "a string"),
                "failed_checks": ("list", str, "a list of strings"),
                "conditions": ("list", dict, "a list of objects"),
                "lyapunov": ("list", dict, "a list of objects"),
                "notes": (list, "a list"), "reasons": (list, "a list"),
                "margins": ("map", dict, "an object of objects (velocity, angular)"),
                "ultimate_bound": ("map", dict, "an object of objects"),
                "tracking_margin": ((dict, type(None)), "an object or null"),
                "tracking_at_bound": ((dict, type(None)), "an object or null"),
                "disturbance_bound": ((list, dict), "a list [dv, dw] or an object")}


def check_shape(path, data, shape):
    """Names the first key whose value is not of the type the report reads (a hand-edited or
    truncated file), instead of failing somewhere inside the drawing."""
    for key, want in shape.items():
        if key not in data:
            continue
        v = data[key]
        if want[0] in ("list", "map"):
            kind, item, text = want
            outer = list if kind == "list" else dict
            items = v if isinstance(v, list) else list(v.values()) if isinstance(v, dict) else None
            ok = isinstance(v, outer) and all(isinstance(x, item) for x in items)
            if not ok and isinstance(v, outer):
                bad = next(x for x in items if not isinstance(x, item))
                fail("%s: %s: expected %s, found an item that is %s" % (path, key, text, type_name(bad)))
        else:
            ok = isinstance(v, want[0]) and not (isinstance(v, bool) and want[0] is not bool)
            text = want[1]
        if not ok:
            fail("%s: %s: expected %s, found %s" % (path, key, text, type_name(v)))


class Section:
    """Turns an unexpected shape of a file's content into a message naming the file."""

    def __init__(self, path):
        self.path = path

    def __enter__(self):
        return self

    def __exit__(self, kind, value, tb):
        if kind is not None and issubclass(kind, (KeyError, TypeError, AttributeError, ValueError, IndexError)):
            fail("%s: unexpected content (%s: %s); expected the file biotrack writes"
                 % (self.path, kind.__name__, value))
        return False


def read_config(run_dir):
    """The run's resolved or tuned config as a dict (python3-yaml), or {}."""
    for name in ("config.resolved.yaml", "tuned.yaml"):
        path = os.path.join(run_dir, name)
        if os.path.isfile(path):
            try:
                import yaml  # python3-yaml; optional

                with open(path) as f:
                    c = yaml.safe_load(f)
                return c if isinstance(c, dict) else {}
            except Exception:  # without the config only the limit lines are lost
                return {}
    return {}


def fault_text(x):
    """What a faults[] entry does, in words: the sensor or the model, and its kind."""
    kind = str(x.get("kind", "state_scale"))
    model = str(x.get("model", ""))
    sensor = {"measurement_bias": "measurement bias of the %s sensor", "dropout": "%s sensor dropout",
              "stuck": "stuck %s sensor", "outliers": "outliers on the %s sensor"}
    if kind in sensor:
        return sensor[kind] % model
    return "%s fault of the %s model" % (kind.replace("_", " "), model)


def end_of(x):
    """The `until` of a fault or step as a number, or None when it never ends (absent, or the
    .inf a resolved config writes)."""
    until = x.get("until")
    if until is None:
        return None
    until = float(until)
    return until if math.isfinite(until) else None


def events_of(config):
    """[(time, label, kind)] of the disturbance step and the faults of a config: a line where each
    starts, labelled with its window, and an unlabelled one (label None) where it ends; kind is
    "fault" or "event"."""
    out = []
    d = config.get("disturbance") if isinstance(config.get("disturbance"), dict) else {}
    kind = str(d.get("type", "none"))
    try:
        if kind == "step":
            at = float(d.get("at", 0.0))
            until = end_of(d)
            if until is not None:
                out += [(at, "disturbance step, %g-%g s" % (at, until), "event"), (until, None, "event")]
            else:
                out.append((at, "disturbance step at %g s" % at, "event"))
        elif kind not in ("none", ""):
            out.append((0.0, "%s disturbance from t = 0" % kind, "event"))
    except (TypeError, ValueError):
        pass
    for x in config.get("faults") or []:
        if isinstance(x, dict):
            try:
                at = float(x.get("at", 0.0))
                until = end_of(x)
                if until is not None:
                    out += [(at, "%s, %g-%g s" % (fault_text(x), at, until), "fault"), (until, None, "fault")]
                else:
                    out.append((at, "%s from %g s" % (fault_text(x), at), "fault"))
            except (TypeError, ValueError):
                pass
    return out


def finite_limit(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) and v > 0 else None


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


def is_number_text(text):
    """Whether a cell reads as a number (with an optional unit or per cent), for alignment."""
    t = text.strip().rstrip("%").strip()
    if t in ("—", "inf", "-inf", "nan"):
        return True
    try:
        float(t)
        return True
    except ValueError:
        return False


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
        self.grids = []  # (title, [column names], [[cells]])
        self.notes = []
        # What the page leads with (what decides a verdict, what ran), before the rest:
        # ("para", html text) | ("grid", title, [column names], [[cells]]) | ("list", title, [text])
        self.lead = []
        self.lists = []  # (title, [text]): notes as readable text, after the lead

    def save(self, fig, name, title, caption):
        path = os.path.join(self.out_dir, name)
        tmp = os.path.join(self.out_dir, ".%s.tmp" % name)
        try:
            fig.savefig(tmp, bbox_inches="tight", format="png")
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except OSError as e:
            try:
                os.remove(tmp)
            except OSError:
                pass
            fail("%s: cannot be written: %s" % (path, e.strerror or e))
        finally:
            plt.close(fig)
        self.figures.append((name, title, caption))


EVENT = "#9467bd"  # disturbance onset: purple


def mark_events(ax, events, label=True):
    """Vertical lines where the disturbance step and the faults start (labelled) and end."""
    for t, text, kind in events:
        color = FAULT if kind == "fault" else EVENT
        ax.axvline(t, color=color, linestyle="--" if kind == "fault" else "-.", linewidth=1.2,
                   label=text if (label and text) else None)


def mark_limit(ax, limit, text, color="#d62728"):
    """Dotted lines at +-limit, labelled once."""
    if limit is None:
        return
    ax.axhline(limit, color=color, linestyle=":", linewidth=1.5, label=text)
    ax.axhline(-limit, color=color, linestyle=":", linewidth=1.5)


def annotate_jump(ax, t, y, name, unit, start_from=None, start_name=""):
    """Marks the largest sample-to-sample change of y, counting the step at t = 0 from
    `start_from` (the robot's own value there, which a command starts away from) as one."""
    if len(y) < 2:
        return
    d = np.abs(np.diff(y))
    k = int(np.argmax(d))
    if start_from is not None and np.isfinite(start_from) and abs(y[0] - start_from) > d[k]:
        jump = abs(y[0] - start_from)
        ax.annotate("largest jump %s = %.3g %s\nat t = 0, from %s = %.3g" % (name, jump, unit, start_name,
                                                                         start_from),
                    xy=(t[0], y[0]), xytext=(25, -22 if y[0] > start_from else 22), textcoords="offset points",
                    ha="left", va="top" if y[0] > start_from else "bottom",
                    arrowprops=dict(arrowstyle="->", color="black", lw=1.0), fontsize=10,
                    bbox=dict(boxstyle="round", fc="white", ec="#999999", alpha=0.9))
        return
    if d[k] <= 0:
        return
    # The label sits beside the jump: to its right in the first half of the run, to its left in
    # the second, above it when the jump is in the lower half of the axis and below otherwise.
    right = t[k + 1] < 0.5 * (t[0] + t[-1])
    lo, hi = np.nanmin(y), np.nanmax(y)
    up = (y[k + 1] - lo) < 0.5 * (hi - lo) if hi > lo else True
    ax.annotate("largest jump %s = %.3g %s\nat t = %.2f s" % (name, d[k], unit, t[k + 1]),
                xy=(t[k + 1], y[k + 1]), xytext=(25 if right else -25, 22 if up else -22),
                textcoords="offset points", ha="left" if right else "right", va="bottom" if up else "top",
                arrowprops=dict(arrowstyle="->", color="black", lw=1.0), fontsize=10,
                bbox=dict(boxstyle="round", fc="white", ec="#999999", alpha=0.9))


def limit_lines(ax, limits, key, unit):
    """The limits that apply to a signal: the robot's (torque) and the tuning problem's bounds."""
    seen = set()
    for source, value in limits.get(key, []):
        if value is not None and value not in seen:
            seen.add(value)
            mark_limit(ax, value, "%s ±%.3g %s" % (source, value, unit),
                       color="#d62728" if source.startswith("robot") else "#e377c2")


def with_gaps_at_jumps(x, y):
    """A path with NaN between two points farther apart than 20 median steps (the step path's
    jump at 8 s), so that it is drawn with a gap there, not a line across."""
    x, y = np.array(x, dtype=float), np.array(y, dtype=float)
    steps = np.hypot(np.diff(x), np.diff(y))
    finite = steps[np.isfinite(steps)]
    if not len(finite):
        return x, y
    cut = np.flatnonzero(steps > 20 * max(float(np.median(finite)), 1e-12)) + 1
    return np.insert(x, cut, np.nan), np.insert(y, cut, np.nan)


def simulate_figures(rep, tr, summary, events=(), limits=None, prefix="", label=""):
    limits = limits or {}
    t = tr["t"]
    status = summary.get("status", "?") if summary else "?"

    # Path against the reference.
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    xd, yd = with_gaps_at_jumps(tr["xd"], tr["yd"])
    ax.plot(xd, yd, color=REF, linestyle="--", label="reference (x_d, y_d)")
    ax.plot(tr["x"], tr["y"], color=ACT, label="robot (x, y)")
    if "x_hat" in tr:
        ax.plot(tr["x_hat"], tr["y_hat"], color=EST, linestyle=":", label="estimate (x̂, ŷ)")
    ax.plot(tr["x"][0], tr["y"][0], "o", color=ACT, markersize=8, label="robot start")
    ax.plot(tr["xd"][0], tr["yd"][0], "s", color=REF, markersize=7, label="reference start")
    ax.plot(tr["x"][-1], tr["y"][-1], "x", color=ACT, markersize=9, mew=2, label="robot at t = %.3g s" % t[-1])
    # Equal scales, unless the path is a long lane: at equal scales a 40 m lane spans +-20 m
    # across and hides a 0.5 m offset, so its axes follow the data (and say so).
    xs = np.concatenate([tr["x"], tr["xd"]])
    ys = np.concatenate([tr["y"], tr["yd"]])
    xs, ys = xs[np.isfinite(xs)], ys[np.isfinite(ys)]
    span_x = float(np.ptp(xs)) if len(xs) else 0.0
    span_y = float(np.ptp(ys)) if len(ys) else 0.0
    elongated = len(xs) > 0 and len(ys) > 0 and min(span_x, span_y) < max(span_x, span_y) / 8
    if elongated:
        pad = 0.1 * max(min(span_x, span_y), 0.05 * max(span_x, span_y), 0.1)
        if span_y < span_x:
            ax.set_ylim(float(np.min(ys)) - pad, float(np.max(ys)) + pad)
        else:
            ax.set_xlim(float(np.min(xs)) - pad, float(np.max(xs)) + pad)
    else:
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]" + (" (axes not to the same scale)" if elongated else ""))
    ax.set_ylabel("y [m]")
    fe = (summary or {}).get("metrics", {}).get("final_error", {})
    extra = ""
    if fe:
        extra = "\nfinal error e1 = %.3g m, e2 = %.3g m, e3 = %.3g rad" % (fe.get("e1", 0), fe.get("e2", 0), fe.get("e3", 0))
    ax.set_title("%sPath against the reference (status: %s)%s" % (label, status, extra))
    ax.legend(loc="best")
    rep.save(fig, prefix + "path.png", label + "Path", "The robot's path (blue) against the reference (dashed).")

    # Velocities: commanded v_r, w_r against the actual v, omega.
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.5), sharex=True)
    for ax, cmd, act, hat, name, unit in ((axes[0], "vr", "v", "v_hat", "v", "m/s"),
                                          (axes[1], "wr", "omega", "omega_hat", "ω", "rad/s")):
        ax.plot(t, tr[cmd], color=CMD, label="%s_r (kinematic law's command)" % name)
        ax.plot(t, tr[act], color=ACT, linestyle="--", label="%s (robot)" % name)
        if hat in tr:
            ax.plot(t, tr[hat], color=EST, linewidth=0.8, alpha=0.8, label="%s estimate" % name)
        annotate_jump(ax, t, tr[cmd], "Δ%s_r" % name, unit, start_from=float(tr[act][0]),
                      start_name="the robot's %s(0)" % name)
        limit_lines(ax, limits, "v" if act == "v" else "omega", unit)
        mark_events(ax, events, label=True)
        ax.set_ylabel("%s [%s]" % (name, unit))
        ax.legend(loc="lower right", fontsize=9)
    axes[0].set_title(label + "Commanded and actual velocities")
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    rep.save(fig, prefix + "velocities.png", label + "Velocities",
             "The kinematic law's commands v_r, ω_r (orange) and the robot's v, ω (dashed); the box "
             "marks the largest sample-to-sample jump of the command; dotted lines are the bounds "
             "that apply, vertical lines the disturbance onset and faults.")

    # Wheel torques.
    fig, ax = plt.subplots(figsize=(10, 4.5))
    ax.plot(t, tr["tau_l"], color="#9467bd", label="τ_L (left wheel)")
    ax.plot(t, tr["tau_r"], color="#8c564b", label="τ_R (right wheel)", alpha=0.85)
    m = (summary or {}).get("metrics", {})
    title = label + "Wheel torques"
    if m:
        title += "  (max |τ| = %.3g N m, total variation = %.3g N m)" % (
            max(m.get("max_abs", {}).get("tau_l", 0), m.get("max_abs", {}).get("tau_r", 0)),
            m.get("torque_total_variation", 0))
    ax.set_title(title)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("τ [N m]")
    limit_lines(ax, limits, "tau", "N m")
    mark_events(ax, events)
    # A spike at one sample would squash the rest: clip the view to the 0.5-99.5 % range when
    # the extremes are far outside it, and say so.
    both = np.concatenate([tr["tau_l"], tr["tau_r"]])
    lo, hi = np.percentile(both, [0.5, 99.5])
    span = hi - lo
    if span > 0 and (both.max() > hi + 3 * span or both.min() < lo - 3 * span):
        ax.set_ylim(lo - 0.5 * span, hi + 0.5 * span)
        ax.text(0.01, 0.02, "view clipped: peaks reach %.3g / %.3g N m" % (both.min(), both.max()),
                transform=ax.transAxes, fontsize=9, color="#555555")
    ax.legend(loc="best", fontsize=9)
    fig.tight_layout()
    rep.save(fig, prefix + "torques.png", label + "Wheel torques",
             "Left and right wheel torques of the torque law, with the limits that apply (dotted).")

    # Tracking errors: the true ones (the robot's state) solid; with estimation the ones the
    # controller perceived from its estimates (e1_hat .. e5_hat) dashed beside them.
    perceived = all(("e%d_hat" % i) in tr for i in range(1, 6))
    fig, axes = plt.subplots(3, 1, figsize=(10, 7.5), sharex=True)
    panels = ((0, "e1", "e1 (along track)", "#1f77b4"), (0, "e2", "e2 (cross track)", "#ff7f0e"),
              (1, "e3", "e3 (heading)", "#2ca02c"), (2, "e4", "e4 = v_r − v [m/s]", "#1f77b4"),
              (2, "e5", "e5 = ω_r − ω [rad/s]", "#ff7f0e"))
    for i, col, name, color in panels:
        axes[i].plot(t, tr[col], color=color, label=name + (" true" if perceived else ""))
        if perceived:
            axes[i].plot(t, tr[col + "_hat"], color=color, linestyle="--", linewidth=0.9, alpha=0.8,
                         label=col + " perceived (from the estimates)")
    axes[0].set_ylabel("[m]")
    axes[1].set_ylabel("[rad]")
    axes[2].set_xlabel("t [s]")
    for i, ax in enumerate(axes):
        ax.axhline(0, color="black", linewidth=0.6)
        mark_events(ax, events, label=(i == 0))
        ax.legend(loc="upper right", fontsize=9)
    ise = m.get("ise", {}) if m else {}
    axes[0].set_title(label + "Tracking errors" + ("  (ISE e1 %.3g, e2 %.3g m² s, e3 %.3g rad² s)" % (
        ise.get("e1", 0), ise.get("e2", 0), ise.get("e3", 0)) if ise else ""))
    fig.tight_layout()
    rep.save(fig, prefix + "errors.png", label + "Tracking errors", "Body-frame position errors e1, e2, heading error e3 "
             "and velocity-loop errors e4, e5" + (": the true ones (the robot's state against the reference, "
             "solid) and those the controller perceived from its filters' estimates (dashed); the ISE is of the "
             "true ones." if perceived else "."))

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
            line = "estimate − truth"
            if truth in rmse:
                line += " (RMSE %.3g %s)" % (rmse[truth], unit)
            ax.plot(t, tr[hat] - tr[truth], color=EST, label=line)
            mark_events(ax, events, label=(ax is axes[0]))
            ax.axhline(0, color="black", linewidth=0.6)
            ax.set_ylabel("%s [%s]" % (truth, unit))
            ax.legend(loc="upper right", fontsize=9)
        sw = (summary or {}).get("filter_switches")
        axes[0].set_title("Estimation errors" + (" (filter switches: velocity %s, pose %s samples)" % (
            sw.get("velocity"), sw.get("pose")) if sw else "") + (
            "; red dashed: faults" if any(kind == "fault" for _, _, kind in events) else ""))
        axes[-1].set_xlabel("t [s]")
        fig.tight_layout()
        rep.save(fig, prefix + "estimates.png", label + "Estimates against the truth",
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


def tune_scenarios(rep, run_dir, tuning, binary, limits):
    """Each scenario simulated at the base and at the tuned gains, against the problem's bounds."""
    files = sorted(glob.glob(os.path.join(run_dir, "scenarios", "*.yaml")))
    if not files:
        return
    if not binary:
        rep.notes.append("base against tuned trajectories need the biotrack binary (run `biotrack report`)")
        return
    params = tuning.get("parameters") if isinstance(tuning.get("parameters"), dict) else {}
    base_sets = []
    for key, q in params.items():
        if isinstance(q, dict) and isinstance(q.get("initial"), (int, float)):
            for k in [key] + [t for t in q.get("tied", []) if isinstance(t, str)]:
                base_sets += ["--set", "%s=%r" % (k, float(q["initial"]))]
    work = tempfile.mkdtemp(prefix="biotrack-report-")
    try:
        for path in files:
            name = os.path.splitext(os.path.basename(path))[0]
            runs = {}
            for which, extra in (("base", base_sets), ("tuned", [])):
                out = os.path.join(work, "%s-%s" % (name, which))
                r = subprocess.run([binary, "simulate", path, "-q", "--out", out] + extra,
                                   stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
                tr_path = os.path.join(out, "trajectory.csv")
                if os.path.isfile(tr_path):
                    runs[which] = read_csv(tr_path)
                else:
                    rep.notes.append("scenario %s (%s gains) did not run: %s" % (name, which, r.stdout.strip()[-300:]))
            if len(runs) < 2:
                continue
            fig = plt.figure(figsize=(12, 6.5))
            gs = fig.add_gridspec(3, 2, width_ratios=[1.1, 1.4])
            ax = fig.add_subplot(gs[:, 0])
            b, tu = runs["base"], runs["tuned"]
            ax.plot(tu["xd"], tu["yd"], color=REF, linestyle="--", label="reference")
            ax.plot(b["x"], b["y"], color="#7f7f7f", label="base gains")
            ax.plot(tu["x"], tu["y"], color=ACT, label="tuned gains")
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            ax.set_title("Scenario %s: path" % name)
            ax.legend(loc="best", fontsize=9)
            panels = ((lambda r: np.abs(r["v"]), lambda r: np.abs(r["vr"]), "|v|, |v_r| [m/s]", "v", "m/s"),
                      (lambda r: np.abs(r["omega"]), lambda r: np.abs(r["wr"]), "|ω|, |ω_r| [rad/s]", "omega", "rad/s"),
                      (lambda r: np.maximum(np.abs(r["tau_l"]), np.abs(r["tau_r"])), None, "max |τ| [N m]", "tau", "N m"))
            for i, (f, g, ylabel, key, unit) in enumerate(panels):
                a = fig.add_subplot(gs[i, 1])
                a.plot(b["t"], f(b), color="#7f7f7f", linewidth=1.2, label="base")
                a.plot(tu["t"], f(tu), color=ACT, linewidth=1.2, label="tuned")
                if g is not None:
                    a.plot(tu["t"], g(tu), color=CMD, linewidth=0.9, linestyle="--", label="tuned command")
                for source, value in limits.get(key, []):
                    if value is not None:
                        a.axhline(value, color="#e377c2" if not source.startswith("robot") else "#d62728",
                                  linestyle=":", linewidth=1.5, label="%s %.3g %s" % (source, value, unit))
                a.set_ylabel(ylabel)
                a.legend(loc="upper right", fontsize=8, ncol=2)
            a.set_xlabel("t [s]")
            fig.tight_layout()
            rep.save(fig, "scenario-%s.png" % name, "Scenario %s: base against tuned" % name,
                     "The scenario's path, speeds and torque at the base gains (gray) and the tuned "
                     "gains (blue), against the tuning problem's bounds (dotted).")
    finally:
        import shutil

        shutil.rmtree(work, ignore_errors=True)


def constraint_grid(rep, tuning):
    cs = tuning.get("constraints")
    if not isinstance(cs, dict) or not cs:
        return
    rows = []
    for name, c in cs.items():
        if not isinstance(c, dict):
            continue
        rows.append([name, c.get("rule", ""), fmt(c.get("limit")), fmt(c.get("initial")), fmt(c.get("value")),
                     "yes" if c.get("satisfied") else "NO"])
    rep.grids.append(("Constraints (tuning.json): base against tuned",
                      ["constraint", "rule", "limit", "base", "tuned", "satisfied"], rows))
    params = tuning.get("parameters")
    if isinstance(params, dict):
        prow = []
        for k, q in params.items():
            if isinstance(q, dict):
                prow.append([k, fmt(q.get("lower")), fmt(q.get("upper")), fmt(q.get("initial")), fmt(q.get("final")),
                             q.get("on_bound") or ""])
        rep.grids.append(("Parameters (tuning.json)", ["gain", "lower", "upper", "base", "tuned", "on a bound"], prow))


def channel_bound(verify, i):
    b = verify.get("disturbance_bound")
    if isinstance(b, list) and len(b) == 2:
        return b[i]
    if isinstance(b, dict):
        return b.get(("velocity", "angular")[i], b.get(("dv", "dw")[i]))
    return None


def note_text(n):
    if isinstance(n, str):
        return n
    if isinstance(n, dict):
        return "; ".join("%s: %s" % (k, v) for k, v in flatten("", n, []))
    return fmt(n)


def quotient(a, b):
    """a / b where both are numbers and b > 0, else None (a cell shown as —)."""
    return a / b if isinstance(a, (int, float)) and isinstance(b, (int, float)) and b > 0 else None


def share_text(x):
    return "—" if not isinstance(x, (int, float)) else "%.3g %%" % (100.0 * x)


def verify_lead(rep, verify):
    """What decides the verdict, first: the verdict and its scope, the reasons, the dynamic
    loops' margins as deployed (plant, torque limit, period) and the wheels' authority against
    the bound, the bound's corners (wheel torque against its limit), the control period against
    the config's, and tracking at the bound."""
    verdict = str(verify.get("verdict", "?"))
    scope = str(verify.get("scope", "dynamic"))
    failed = verify.get("failed_checks") or []
    color = "#2ca02c" if verdict == "pass" else "#d62728"
    rep.lead.append(("para", "<p class='verdict'>Verdict: <b style='color:%s'>%s</b> "
                     "(scope <code>%s</code>)%s</p>" % (
                         color, html.escape(verdict.upper()), html.escape(scope),
                         "; failed checks: " + html.escape(", ".join(map(str, failed))) if failed else "")))
    reasons = [note_text(n) for n in (verify.get("reasons") or [])]
    if reasons:
        rep.lead.append(("list", "Why", reasons))
    margins = verify.get("margins", {}) if isinstance(verify.get("margins"), dict) else {}
    rows = []
    for i, (ch, label) in enumerate((("velocity", "velocity loop [m/s²]"), ("angular", "angular loop [rad/s²]"))):
        m = margins.get(ch) if isinstance(margins.get(ch), dict) else {}
        bound = channel_bound(verify, i)
        deployed = m.get("deployed")
        ratio = quotient(deployed, bound)
        authority = m.get("torque_authority")
        authority_text = (fmt(authority) if authority is not None
                          else "no torque limit" if "torque_authority" in m else "—")
        rows.append([label, fmt(deployed), fmt(m.get("deployed_analytic")), authority_text, fmt(bound), fmt(ratio),
                     "—" if ratio is None else ("yes" if ratio > 1 else "NO")])
    if any(r[1] != "—" for r in rows):
        rep.lead.append(("grid", "Margins as deployed (what the verdict reads)",
                         ["loop", "margin as deployed (numerical)", "closed form", "wheels' torque authority",
                          "disturbance bound", "margin / bound", "above the bound"], rows))
    corners = verify.get("corners") or []
    tb = verify.get("tracking_at_bound") or {}
    tracking = {c.get("corner"): c for c in tb.get("corners", []) if isinstance(c, dict)}
    limited = any(isinstance((margins.get(ch) or {}).get("torque_authority"), (int, float))
                  for ch in ("velocity", "angular"))
    if corners or tracking:
        rows = []
        names = [c.get("corner") for c in corners if isinstance(c, dict)] or list(tracking)
        by_name = {c.get("corner"): c for c in corners if isinstance(c, dict)}
        for name in names:
            c = by_name.get(name, {})
            t = tracking.get(name, {})
            rows.append([name, share_text(c.get("torque_share")) if limited else "no torque limit",
                         "—" if "holds" not in c else ("holds" if c.get("holds") else "DOES NOT HOLD"),
                         fmt(t.get("max_position_error")) if t else "—",
                         fmt(tb.get("tolerance")) if t else "—",
                         "—" if not t else ("holds" if t.get("holds") else "FAILS")])
        rep.lead.append(("grid", "Corners of the bound (both channels at once)",
                         ["corner", "wheel torque, share of its limit", "dynamic loops",
                          "tracking: largest position error [m]", "tolerance [m]", "tracking"], rows))
    cp = verify.get("control_period")
    if isinstance(cp, dict):
        detail = cp.get("dynamic_detail") or {}
        dyn = cp.get("max_dynamic") or {}
        rows = []
        for ch in ("velocity", "angular"):
            period = (detail.get(ch) or {}).get("period")
            limit = dyn.get(ch)
            ratio = quotient(limit, period)
            rows.append(["%s loop stable" % ch, fmt(period), fmt(limit), fmt(ratio)])
        if cp.get("max_tracking") is not None:
            period = (detail.get("velocity") or {}).get("period")
            limit = cp.get("max_tracking")
            tol = (cp.get("tracking_detail") or {}).get("tolerance")
            ratio = quotient(limit, period)
            rows.append(["tracking within %s m" % fmt(tol), fmt(period), fmt(limit), fmt(ratio)])
        rep.lead.append(("grid", "Control period", ["holds", "the config's period [s]", "up to [s]",
                                                    "up to / the config's"], rows))


def verify_figures(rep, verify):
    verify_lead(rep, verify)
    # Every note the verifier wrote, whatever analysis it comes from, as text.
    notes = [note_text(n) for n in (verify.get("notes") or []) if isinstance(verify.get("notes"), list)]
    if notes:
        rep.lists.append(("Notes of the verifier", notes))
    margins = verify.get("margins", {})
    tracking = verify.get("tracking_margin") or {}  # null where tune skipped its bisections
    channels = [("velocity", "velocity loop [m/s²]"), ("angular", "angular loop [rad/s²]")]
    if not margins and not tracking:
        rep.notes.append("verify.json has no margins")
        return
    rows = []
    for i, (ch, label) in enumerate(channels):
        bound = channel_bound(verify, i)
        for kind, value in (("analytic", margins.get(ch, {}).get("analytic")),
                            ("numerical", margins.get(ch, {}).get("numerical")),
                            ("tracking", tracking.get(ch))):
            if isinstance(value, (int, float)):
                ratio = value / bound if isinstance(bound, (int, float)) and bound > 0 else None
                rows.append([label, kind, fmt(float(value)), fmt(bound), fmt(ratio),
                             "yes" if ratio is None or ratio > 1 else "NO"])
    rep.grids.append(("Nominal margins (the plant equal to robot:, no torque limit; the verdict reads "
                      "those as deployed, above)", ["loop", "margin", "value", "bound",
                                                    "value / bound", "above the bound"], rows))
    ub = verify.get("ultimate_bound", {})
    ncols = 2 if ub else 1
    fig, axes = plt.subplots(1, ncols, figsize=(6.5 * ncols, 5), squeeze=False)
    ax = axes[0][0]
    kinds = [("deployed", "as deployed (decides)", "#d62728"),
             ("analytic", "nominal, analytic k min(B, D)", "#1f77b4"),
             ("numerical", "nominal, numerical (bisection)", "#ff7f0e"),
             ("tracking", "tracking margin", "#2ca02c")]
    width = 0.2
    shown, zero_margin = [], False
    for j, (kind, label, color) in enumerate(kinds):
        vals = []
        for ch, _ in channels:
            v = tracking.get(ch) if kind == "tracking" else margins.get(ch, {}).get(kind)
            vals.append(v if isinstance(v, (int, float)) else np.nan)
        shown += [v for v in vals if np.isfinite(v) and v > 0]
        zero_margin = zero_margin or any(v == 0 for v in vals)  # a bar a log scale cannot draw
        xs = np.arange(len(channels)) + (j - 1.5) * width
        bars = ax.bar(xs, vals, width, label=label, color=color)
        for b, v in zip(bars, vals):
            if np.isfinite(v):
                ax.text(b.get_x() + b.get_width() / 2, v, "%.3g" % v, ha="center", va="bottom", fontsize=9)
    for i in range(len(channels)):
        b = channel_bound(verify, i)
        if isinstance(b, (int, float)):
            ax.hlines(b, i - 2.1 * width, i + 2.1 * width, colors="black", linestyles="--", linewidth=2,
                      label="disturbance bound" if i == 0 else None)
            ax.text(i - 2.1 * width, b, "bound %.3g" % b, color="black", va="bottom", ha="left", fontsize=9)
    ax.set_xticks(np.arange(len(channels)))
    ax.set_xticklabels([c[1] for c in channels])
    bounds = [b for b in (channel_bound(verify, 0), channel_bound(verify, 1)) if isinstance(b, (int, float)) and b > 0]
    if shown and bounds and not zero_margin and max(shown) > 20 * min(bounds + shown):
        # Margins far above the bound (or far apart) would leave it a line at the bottom.
        ax.set_yscale("log")
        low, high = min(bounds + shown), max(bounds + shown)
        ax.set_ylim(low / 3, high * 30)  # room for the legend above the bars
        ax.set_ylabel("largest constant disturbance (log scale)")
    else:
        top = ax.get_ylim()[1]
        ax.set_ylim(0, top * 1.45)  # room for the legend above the bars
        ax.set_ylabel("largest constant disturbance")
    ax.set_title("Margins against the disturbance bound (verdict: %s, scope %s)"
                 % (verify.get("verdict", "?"), verify.get("scope", "dynamic")))
    ax.legend(loc="upper center", fontsize=9, ncol=2)
    if ub:
        ax = axes[0][1]
        names = [k for k in ub.keys() if isinstance(ub[k], dict)]
        series = [("predicted", "predicted A δ / (k B − δ)", "#1f77b4"),
                  ("measured", "dynamic loop alone, settled", "#ff7f0e"),
                  ("closed_loop_final", "closed loop, final", "#2ca02c")]
        xs = np.arange(len(names))
        w = 0.8 / len(series)
        for j, (key, label, color) in enumerate(series):
            vals = [ub[k].get(key, np.nan) if isinstance(ub[k].get(key), (int, float)) else np.nan for k in names]
            bars = ax.bar(xs + (j - 1) * w, vals, w, label=label, color=color)
            for bb, v in zip(bars, vals):
                if np.isfinite(v):
                    ax.text(bb.get_x() + bb.get_width() / 2, v, "%.3g" % v, ha="center", va="bottom", fontsize=8)
        ax.set_xticks(xs)
        ax.set_xticklabels(["%s (δ = %s)" % (k, fmt(ub[k].get("delta"))) for k in names])
        ax.set_ylabel("settled |velocity error| e4, e5")
        ax.set_title("Ultimate bound and the closed loop's final errors")
        ax.set_ylim(0, ax.get_ylim()[1] * 1.35)
        ax.legend(loc="upper center", fontsize=9, ncol=2)
        rep.grids.append(("Ultimate bound (verify.json)", ["loop", "δ", "predicted", "dynamic loop settled",
                                                          "closed loop final", "settle time [s]"],
                          [[k, fmt(ub[k].get("delta")), fmt(ub[k].get("predicted")), fmt(ub[k].get("measured")),
                            fmt(ub[k].get("closed_loop_final")), fmt(ub[k].get("settle_time"))] for k in names]))
    fig.tight_layout()
    rep.save(fig, "margins.png", "Margins", "The dynamic loops' margins as deployed (red: what the "
             "verdict reads), their nominal analytic and numerical margins and the whole loop's "
             "tracking margin, against the disturbance bound (black dashed); the predicted ultimate "
             "bound against the simulated settled and closed-loop final errors.")


UNITS = {"ise.e1": "m² s", "ise.e2": "m² s", "ise.e3": "rad² s", "iae.e1": "m s", "iae.e2": "m s",
         "iae.e3": "rad s", "final_error.e1": "m", "final_error.e2": "m", "final_error.e3": "rad",
         "final_error.e4": "m/s", "final_error.e5": "rad/s", "torque_total_variation": "N m",
         "control_energy": "N² m² s", "max_torque_demand": "N m", "rmse.v": "m/s", "rmse.omega": "rad/s", "rmse.x": "m", "rmse.y": "m",
         "rmse.theta": "rad", "max |τ|": "N m", "max |v|": "m/s", "max |ω|": "rad/s"}


def unit_of(name):
    if name in UNITS:
        return UNITS[name]
    leaf = name.split(".")[-1]
    if name.startswith(("max_abs.", "max_step.")):
        return {"vr": "m/s", "v": "m/s", "wr": "rad/s", "omega": "rad/s", "tau_l": "N m", "tau_r": "N m"}.get(leaf, "")
    return ""


def campaign_figures(rep, camp, summary=None, limits=None):
    status = camp.get("status")
    n = len(status) if isinstance(status, list) else len(next(iter(camp.values())))
    derived = {}
    if "max_abs.tau_l" in camp and "max_abs.tau_r" in camp:
        derived["max |τ|"] = np.maximum(camp["max_abs.tau_l"], camp["max_abs.tau_r"])
    if "max_abs.v" in camp:
        derived["max |v|"] = camp["max_abs.v"]
    if "max_abs.omega" in camp:
        derived["max |ω|"] = camp["max_abs.omega"]
    wanted = ["ise.e1", "ise.e2", "ise.e3", "final_error.e1", "final_error.e2", "final_error.e3",
              "max |τ|", "max |v|", "max |ω|", "torque_total_variation", "rmse.v", "rmse.x"]
    cols = dict((c, camp[c]) for c in camp if isinstance(camp[c], np.ndarray))
    cols.update(derived)
    shown = [c for c in wanted if c in cols]
    if not shown:
        shown = [c for c in cols if c not in ("sample", "seed")][:6]
    if not shown:
        rep.notes.append("campaign.csv has no numeric metric columns")
        return
    smetrics = (summary or {}).get("metrics", {}) if isinstance(summary, dict) else {}
    ncols = 3 if len(shown) > 2 else len(shown)
    nrows = int(math.ceil(len(shown) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.4 * ncols, 3.5 * nrows), squeeze=False)
    for ax, c in zip(axes.flat, shown):
        v = cols[c][np.isfinite(cols[c])]
        bins = max(1, int(round(math.sqrt(len(v))))) if len(v) else 1  # about sqrt(N) bins
        ax.hist(v, bins=bins, color=ACT, alpha=0.8)
        if len(v):
            # The worst sample is the one of largest magnitude (as summary.json's "worst").
            worst = v[int(np.argmax(np.abs(v)))]
            if isinstance(smetrics.get(c), dict) and isinstance(smetrics[c].get("worst"), (int, float)):
                worst = smetrics[c]["worst"]
            ax.axvline(np.median(v), color="black", linestyle="--", label="median %.3g" % np.median(v))
            ax.axvline(worst, color=FAULT, linestyle=":", linewidth=2, label="worst %.3g" % worst)
            ax.legend(fontsize=8)
        if c == "max |τ|":
            for source, bound in (limits or {}).get("tau", []):
                ax.axvline(bound, color="black", linewidth=2, label="%s %.3g" % (source, bound))
            ax.legend(fontsize=8)
        u = unit_of(c)
        ax.set_xlabel("%s%s" % (c, " [%s]" % u if u else ""), fontsize=10)
        ax.set_ylabel("samples")
        ax.set_title("%s (%d bins)" % (c, bins), fontsize=10)
    for ax in list(axes.flat)[len(shown):]:
        ax.axis("off")
    failed = sum(1 for s_ in status if s_ != "ok") if isinstance(status, list) else 0
    fig.suptitle("Campaign: %d samples, %d not ok" % (n, failed))
    fig.tight_layout()
    rep.save(fig, "campaign.png", "Campaign", "Distribution of the campaign's metrics over the samples "
             "(about sqrt(N) bins); the worst sample is the one of largest magnitude.")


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
             "p.verdict{font-size:1.4em}li{margin:0.3em 0}"
             "figure{margin:1.5em 0}img{max-width:100%;border:1px solid #eee}"
             "figcaption{color:#555}</style></head><body>",
             "<h1>%s</h1>" % html.escape(title),
             "<p>Run directory: <code>%s</code></p>" % html.escape(os.path.abspath(rep.run_dir))]
    for note in rep.notes:
        parts.append("<p><em>%s</em></p>" % html.escape(note))
    if rep.figures:
        parts.append("<p>Figures: " + ", ".join("<a href='#%s'>%s</a>" % (html.escape(f), html.escape(t))
                                               for f, t, _ in rep.figures) + "</p>")

    def cell(c):
        # Numbers right-aligned in a fixed-width font; words as text.
        text = str(c)
        return "<td class='%s'>%s</td>" % ("num" if is_number_text(text) else "text", html.escape(text))

    def grid(name, header, rows):
        parts.append("<h2>%s</h2><table>" % html.escape(name))
        if any(str(h) for h in header):
            parts.append("<tr>%s</tr>" % "".join("<th>%s</th>" % html.escape(str(h)) for h in header))
        for r in rows:
            parts.append("<tr>%s</tr>" % "".join(cell(c) for c in r))
        parts.append("</table>")

    def bullets(name, items):
        parts.append("<h2>%s</h2><ul>%s</ul>" % (html.escape(name), "".join(
            "<li>%s</li>" % html.escape(str(i)) for i in items)))

    for block in rep.lead:
        if block[0] == "para":
            parts.append(block[1])  # built from escaped text
        elif block[0] == "grid":
            grid(*block[1:])
        else:
            bullets(*block[1:])
    for name, items in rep.lists:
        bullets(name, items)
    for name, header, rows in rep.grids:
        grid(name, header, rows)
    for name, rows in rep.tables:
        parts.append("<h2>%s</h2><table>" % html.escape(name))
        for k, v in rows:
            parts.append("<tr><th>%s</th>%s</tr>" % (html.escape(str(k)), cell(v)))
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
    tmp = os.path.join(rep.out_dir, ".report.html.tmp")
    try:
        with open(tmp, "w") as fh:
            fh.write("\n".join(parts) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError:
        try:
            os.remove(tmp)
        except OSError:
            pass
        raise
    return path


def prepare_out(out_dir):
    """Creates --out, or names why it cannot be used."""
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        fail("--out %s: is a file; expected a folder for the figures and report.html" % out_dir)
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        fail("--out %s: cannot create the folder: %s" % (out_dir, e.strerror or e))
    if not os.access(out_dir, os.W_OK | os.X_OK):
        fail("--out %s: the folder is not writable" % out_dir)
    for stale in glob.glob(os.path.join(out_dir, ".*.tmp")):  # left by a killed earlier report
        try:
            os.remove(stale)
        except OSError:
            pass


def inline(x):
    """A config value on one line: {mass: 6.5, friction: [0.3, 0.1]} -> "mass 6.5, friction [0.3, 0.1]"."""
    if isinstance(x, dict):
        return ", ".join("%s %s" % (k, ("(%s)" % inline(v)) if isinstance(v, dict) else inline(v))
                         for k, v in x.items()) or "—"
    if isinstance(x, list):
        return "[%s]" % ", ".join(inline(v) for v in x)
    return fmt(x)


def setup_lead(rep, config, title="What ran"):
    """The run's set-up, near the top: which robot the controller models and which it drove,
    the reference, the start, the disturbance, faults and noise, the simulation."""
    if not config:
        return
    rows = []
    robot = config.get("robot") if isinstance(config.get("robot"), dict) else {}
    plant = config.get("plant") if isinstance(config.get("plant"), dict) else {}
    rows.append(["robot (the controller's model)", inline(robot)])
    rows.append(["plant (the robot driven)", inline(plant) if plant else "the controller's model (no plant: block)"])
    for key, name in (("reference", "reference"), ("initial_state", "initial state"),
                      ("disturbance", "disturbance")):
        if key in config:
            rows.append([name, inline(config[key])])
    faults = config.get("faults") if isinstance(config.get("faults"), list) else []
    rows.append(["faults", "; ".join("%s at %s s" % (fault_text(f), fmt(f.get("at"))) for f in faults
                                     if isinstance(f, dict)) or "none"])
    noise = config.get("noise") if isinstance(config.get("noise"), dict) else {}
    for model, block in noise.items():
        if isinstance(block, dict):
            rows.append(["%s noise" % model, inline(block)])
    est = config.get("estimation") if isinstance(config.get("estimation"), dict) else {}
    if est:
        rows.append(["estimation", inline(est)])
    sim = config.get("simulation") if isinstance(config.get("simulation"), dict) else {}
    if sim:
        rows.append(["simulation", inline({k: sim[k] for k in ("mode", "duration", "sample_time") if k in sim})])
    rep.lead.append(("grid", title, ["", ""], rows))


def campaign_config(run_dir):
    """(config dict, path, the run's arguments) of a campaign folder, from its part manifests:
    the config file they name (relative to the working folder they record) as it reads now, and
    the arguments (--set, --seed) the campaign ran it with; or ({}, None, [])."""
    for m in sorted(glob.glob(os.path.join(run_dir, "part-*-of-*.json"))):
        try:
            with open(m) as fh:
                manifest = json.load(fh)
            path = manifest.get("config")
            if not isinstance(path, str):
                continue
            if not os.path.isabs(path):
                path = os.path.join(manifest.get("working_directory") or "", path)
            import yaml  # python3-yaml; optional

            with open(path) as fh:
                c = yaml.safe_load(fh)
            args = manifest.get("arguments")
            return (c if isinstance(c, dict) else {}), path, (args if isinstance(args, list) else [])
        except Exception:  # a moved config: the page goes without what it says
            continue
    return {}, None, []


def campaign_lead(rep, camp, summary, config, config_path):
    """A campaign page's lead: the samples and their statuses, what was varied and how, and the
    metrics over the samples (one row each, not every flattened number of summary.json)."""
    status = camp.get("status")
    n = len(status) if isinstance(status, list) else len(next(iter(camp.values())))
    counts = (summary or {}).get("status_counts") if isinstance(summary, dict) else None
    if not isinstance(counts, dict):
        counts = {}
        for x in status if isinstance(status, list) else []:
            counts[x] = counts.get(x, 0) + 1
    rep.lead.append(("para", "<p class='verdict'>%d samples: %s%s</p>" % (
        n, html.escape(", ".join("%s %s" % (k, v) for k, v in counts.items()) or "—"),
        (" (config <code>%s</code>)" % html.escape(config_path)) if config_path else "")))
    vary = ((config or {}).get("campaign") or {}).get("vary") if isinstance((config or {}).get("campaign"), dict) else None
    metric_prefixes = ("ise.", "iae.", "final_error.", "max_abs.", "max_step.", "rmse.", "torque_total_variation",
                       "control_energy", "max_torque_demand", "saturation_fraction", "filter_switches", "status",
                       "sample", "seed", "message", "end_time")
    drawn = [c for c in camp if not c.startswith(metric_prefixes) and isinstance(camp[c], np.ndarray)]
    if vary or drawn:
        rows = []
        keys = list(vary) if isinstance(vary, dict) else []
        for c in drawn:
            base = c.split("[")[0]
            if base not in keys:
                keys.append(base)
        for k in keys:
            cols = [c for c in drawn if c == k or c.startswith(k + "[")]
            ranges = "; ".join("%s %s .. %s" % (c, fmt(float(np.nanmin(camp[c]))), fmt(float(np.nanmax(camp[c]))))
                               for c in cols if np.isfinite(camp[c]).any())
            rows.append([k, inline(vary[k]) if isinstance(vary, dict) and k in vary else "—", ranges or "—"])
        rep.lead.append(("grid", "What the campaign varied", ["parameter", "distribution", "drawn (min .. max)"], rows))
    smetrics = (summary or {}).get("metrics") if isinstance(summary, dict) else None
    if isinstance(smetrics, dict):
        rows = []
        for name, m in smetrics.items():
            if isinstance(m, dict):
                u = unit_of(name)
                rows.append([name, u or "—"] + [fmt(m.get(k)) for k in ("mean", "p05", "p50", "p95", "worst")]
                            + [fmt(m.get("worst_sample"))])
        rep.grids.append(("Metrics over the samples (summary.json)",
                          ["metric", "unit", "mean", "p05", "p50", "p95", "worst", "worst sample"], rows))


def limits_of(config, tuning):
    """{signal: [(source, bound)]}: the robot's torque limit and the tuning problem's bounds."""
    robot = config.get("robot") if isinstance(config.get("robot"), dict) else {}
    limits = {"tau": [], "v": [], "omega": []}
    if finite_limit(robot.get("torque_limit")):
        limits["tau"].append(("robot torque limit", finite_limit(robot.get("torque_limit"))))
    cs = (tuning or {}).get("constraints") if isinstance(tuning, dict) else None
    if isinstance(cs, dict):
        for name, key in (("max_torque", "tau"), ("max_linear_velocity", "v"), ("max_angular_velocity", "omega")):
            c = cs.get(name)
            if isinstance(c, dict) and finite_limit(c.get("limit")):
                limits[key].append(("tuning bound", finite_limit(c.get("limit"))))
    return limits


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="run directory")
    ap.add_argument("--out", help="output folder (default DIR/report)")
    ap.add_argument("--biotrack", help="the biotrack binary (simulates the tune page's scenarios)")
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args()
    run_dir = args.dir
    if not os.path.isdir(run_dir):
        fail("%s: no such folder (expected a run directory)" % run_dir)
    out_dir = args.out or os.path.join(run_dir, "report")
    prepare_out(out_dir)
    rep = Report(run_dir, out_dir)

    def f(name):
        p = os.path.join(run_dir, name)
        return p if os.path.isfile(p) else None

    kinds = []
    summary = read_json(f("summary.json")) if f("summary.json") else None
    tuning = read_json(f("tuning.json")) if f("tuning.json") else None
    for path, data, fields in ((f("summary.json"), summary, ("metrics", "metrics_perceived", "rmse", "solver")),
                               (f("tuning.json"), tuning, ("constraints", "parameters"))):
        for k in fields:
            if data and k in data and not isinstance(data[k], dict):
                fail("%s: '%s': expected an object, found %s" % (path, k, json.dumps(data[k])[:40]))
    config = read_config(run_dir)
    events = events_of(config)
    limits = limits_of(config, tuning)
    if f("trajectory.csv"):
        kinds.append("simulate")
        tr = read_csv(f("trajectory.csv"))
        need = ["t", "x", "y", "xd", "yd", "vr", "wr", "v", "omega", "tau_l", "tau_r", "e1", "e2", "e3", "e4", "e5"]
        missing = [c for c in need if c not in tr or not isinstance(tr[c], np.ndarray)]
        if missing:
            fail("%s: missing numeric column(s) %s" % (f("trajectory.csv"), ", ".join(missing)))
        if len(tr["t"]) == 0:
            fail("%s: no data rows" % f("trajectory.csv"))
        with Section(f("summary.json") or f("trajectory.csv")):
            simulate_figures(rep, tr, summary, events, limits)
    is_campaign = bool(f("campaign.csv") or glob.glob(os.path.join(run_dir, "part-*-of-*.csv")))
    if summary and "metrics" in summary and not (is_campaign and not f("trajectory.csv")):
        with Section(f("summary.json")):
            rows = [("status", summary.get("status", "?"))]
            if "message" in summary:
                rows.append(("message", summary["message"]))
            rows += flatten("", {k: summary[k] for k in ("metrics", "metrics_perceived", "rmse", "filter_switches",
                                                         "solver")
                                 if k in summary}, [])
            rep.tables.append(("Run summary (summary.json)", rows))
    for name in ("config.resolved.yaml", "tuned.yaml"):
        if f(name):
            try:
                import yaml  # python3-yaml; the table is skipped without it

                with open(f(name)) as fh:
                    cfg = yaml.safe_load(fh) or {}
                rows = flatten("", {k: cfg[k] for k in ("robot", "controller", "disturbance", "simulation",
                                                         "estimation") if k in cfg}, [])
                rep.tables.append(("Config (%s)" % name, rows))
            except Exception as e:  # a figure report without the config table is still useful
                rep.notes.append("%s not shown: %s" % (name, e))
            break
    if f("history.csv"):
        kinds.append("tune")
        with Section(f("history.csv")):
            tune_figures(rep, read_csv(f("history.csv")), tuning)
    if tuning:
        if "tune" not in kinds:
            kinds.append("tune")
        with Section(f("tuning.json")):
            constraint_grid(rep, tuning)
            tune_scenarios(rep, run_dir, tuning, args.biotrack, limits)
            rows = [(k, fmt(tuning[k])) for k in ("initial_cost", "final_cost", "evaluations") if k in tuning]
            rep.tables.append(("Tuning (tuning.json)", rows))
    if f("verify.json"):
        kinds.append("verify")
        verify = read_json(f("verify.json"))
        check_shape(f("verify.json"), verify, VERIFY_SHAPE)
        with Section(f("verify.json")):
            verify_figures(rep, verify)
            rows = [("verdict", verify.get("verdict", "?")),
                    # what the verdict covers, and the checks that decided a fail (verify --scope)
                    ("scope", verify.get("scope", "dynamic")),
                    ("failed checks", ", ".join(verify.get("failed_checks", [])) or "none")]
            tb = verify.get("tracking_at_bound") or {}
            for c in tb.get("corners", []):
                rows.append(("tracking at the bound %s" % c.get("corner", "?"),
                             "%s m (tolerance %s; closed-form steady error %s)%s" % (
                                 fmt(c.get("max_position_error")), fmt(tb.get("tolerance")),
                                 "none" if c.get("steady_position_error", 0) is None
                                 else fmt(c.get("steady_position_error")),
                                 "" if c.get("holds") else ": FAILS")))
            for c in verify.get("conditions", []):
                rows.append(("%s: %s" % (c.get("id", "?"), c.get("expression", "")),
                             "%s > %s: %s%s" % (fmt(c.get("lhs")), fmt(c.get("rhs")),
                                               "holds" if c.get("holds") else "FAILS",
                                               "" if c.get("sufficient", True) else " (not sufficient)")))
            for lyap in verify.get("lyapunov", []):
                rows.append(("lyapunov %s" % lyap.get("id", "?"), "max V̇ %s, %s violations" % (
                    fmt(lyap.get("max_vdot")), fmt(lyap.get("violations")))))
            rep.tables.append(("Verification (verify.json)", rows))
    if not is_campaign:  # after a verdict, which leads where there is one
        setup_lead(rep, config, "What ran" if not f("tuned.yaml") or f("config.resolved.yaml") else
                   "The tuned config (tuned.yaml: the problem's base; its scenarios and samples "
                   "ran others too)")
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
        camp_summary = summary if summary and "metrics" in summary and not f("trajectory.csv") else None
        camp_cfg, camp_cfg_path, camp_args = campaign_config(run_dir)
        with Section(camp_path or parts[0]):
            campaign_lead(rep, camp, camp_summary, camp_cfg, camp_cfg_path)
            setup_lead(rep, camp_cfg, "The config sampled, before the draws (the file as it reads now%s)" % (
                "; the campaign ran it with " + " ".join(map(str, camp_args)) if camp_args else ""))
            campaign_figures(rep, camp, camp_summary, limits_of(camp_cfg, None))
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
                    k: model[k] for k in ("robot", "partial", "noise", "standard_errors", "fit")
                    if k in model}, [])))
            except Exception as e:  # the figure is still useful without the table
                rep.notes.append("model.yaml not shown: %s" % e)
    if not kinds:
        fail("%s: no run files found (expected trajectory.csv, summary.json, history.csv, tuning.json, "
             "verify.json, campaign.csv or model_fit.csv)" % run_dir)
    title = "biotrack %s report: %s" % (" + ".join(kinds), os.path.basename(os.path.abspath(run_dir)))
    try:
        page = write_html(rep, title)
    except OSError as e:
        fail("%s: cannot be written: %s" % (os.path.join(out_dir, "report.html"), e.strerror or e))
    if not args.quiet:
        for name, _, _ in rep.figures:
            print("wrote %s" % os.path.join(out_dir, name))
        print("wrote %s" % page)


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:
        fail("interrupted")
    except MemoryError:
        fail("out of memory")
    except OSError as e:  # e.g. a full disk while writing
        fail("%s: %s" % (getattr(e, "filename", None) or "output", e.strerror or e))
    except Exception as e:  # never a traceback: say what broke
        fail("unexpected %s: %s" % (type(e).__name__, e))
