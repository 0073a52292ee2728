#!/usr/bin/env python3
"""The report's time marks: each fault and step disturbance of a config is named by what it does
(a sensor fault as the sensor's, a model fault as the model's) with its window, and gets a line
where it starts and one where it ends. And a malformed verify.json is named by its key.

usage: report_events_test.py SCRIPT (scripts/biotrack_report.py)
"""
import importlib.util
import sys


def main(script):
    spec = importlib.util.spec_from_file_location("biotrack_report", script)
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    config = {
        "disturbance": {"type": "step", "value": [0.5, 0.5], "at": 8.0, "until": 14.0},
        "faults": [
            {"at": 4.0, "until": 7.0, "model": "velocity", "kind": "measurement_bias", "bias": [0.1, 0]},
            {"at": 9.0, "until": 10.0, "model": "pose", "kind": "dropout"},
            {"at": 12.0, "model": "pose", "kind": "stuck"},
            {"at": 15.0, "until": 19.0, "model": "velocity", "kind": "outliers", "size": 0.3, "rate": 0.01},
            {"at": 2.0, "until": float("inf"), "model": "velocity", "kind": "state_scale", "factors": [1.5, 1.5]},
        ],
    }
    got = report.events_of(config)
    want = [
        (8.0, "disturbance step, 8-14 s", "event"), (14.0, None, "event"),
        (4.0, "measurement bias of the velocity sensor, 4-7 s", "fault"), (7.0, None, "fault"),
        (9.0, "pose sensor dropout, 9-10 s", "fault"), (10.0, None, "fault"),
        (12.0, "stuck pose sensor from 12 s", "fault"),
        (15.0, "outliers on the velocity sensor, 15-19 s", "fault"), (19.0, None, "fault"),
        (2.0, "state scale fault of the velocity model from 2 s", "fault"),
    ]
    if got != want:
        print("events_of:\n  got  %r\n  want %r" % (got, want))
        return 1
    # What a run folder holds: config.resolved.yaml writes `until: .inf` for a fault without an
    # end (python3-yaml reads it as inf), and that is one line where the fault starts.
    import yaml
    resolved = yaml.safe_load("faults:\n  - {at: 4.0, until: .inf, model: pose, kind: increment_scale, "
                              "factors: [1.5, 1.5, 1.2]}\n")
    if report.events_of(resolved) != [(4.0, "increment scale fault of the pose model from 4 s", "fault")]:
        print("a fault without an end: %r" % (report.events_of(resolved),))
        return 1
    # A malformed entry loses its mark, not the report.
    if report.events_of({"faults": [{"at": "soon"}], "disturbance": {"type": "step", "at": []}}) != []:
        print("a malformed fault or step still gave a mark")
        return 1
    # The step path's jump is a gap in the drawn reference, not a line across (one NaN between
    # the last point before and the first after), and a smooth path gets none.
    import numpy as np
    t = np.arange(0, 10, 0.01)
    xd = np.where(t < 8, 2 + t, 11 + t)
    x, y = report.with_gaps_at_jumps(xd, np.where(t < 8, 2.0, 3.0))
    if np.isnan(x).sum() != 1 or not (np.isnan(x[800]) and x[799] < 10.1 and x[801] > 18.9):
        print("with_gaps_at_jumps: the jump at 8 s is not a gap")
        return 1
    if np.isnan(report.with_gaps_at_jumps(t, np.sin(t))[0]).any():
        print("with_gaps_at_jumps: a smooth path got a gap")
        return 1
    # The largest jump of a command counts the step at t = 0 from the robot's own value: CB's
    # w_r starts at 4 rad/s with the robot at rest, more than any jump inside the run.
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots()
    w = np.where(t < 8, 4 * np.exp(-t), 2.0)
    report.annotate_jump(ax, t, w, "Δω_r", "rad/s", start_from=0.0, start_name="ω(0)")
    texts = [a.get_text() for a in ax.texts]
    plt.close(fig)
    if len(texts) != 1 or "4 rad/s" not in texts[0] or "at t = 0, from ω(0) = 0" not in texts[0]:
        print("annotate_jump: the step at t = 0 is not the one named: %r" % texts)
        return 1
    # A malformed verify.json is named by its key and what the report expected there, not by a
    # Python exception's text.
    import contextlib
    import io
    cases = [({"conditions": 5}, "x.json: conditions: expected a list of objects, found a number (5)"),
             ({"verdict": 3}, "x.json: verdict: expected a string, found a number (3)"),
             ({"margins": {"velocity": "high"}}, "x.json: margins: expected an object of objects "
              "(velocity, angular), found an item that is a string (\"high\")"),
             ({"failed_checks": ["a", None]}, "x.json: failed_checks: expected a list of strings, "
              "found an item that is null"),
             ({"scope": True}, "x.json: scope: expected a string, found a boolean (true)")]
    for data, want in cases:
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            try:
                report.check_shape("x.json", data, report.VERIFY_SHAPE)
                print("check_shape took %r" % (data,))
                return 1
            except SystemExit:
                pass
        if err.getvalue().strip() != "biotrack report: error: " + want:
            print("check_shape %r:\n  got  %r\n  want %r" % (data, err.getvalue().strip(), want))
            return 1
    # The layout verify writes (analysis/verify.cc ToJson), nulls at the leaves and where an
    # analysis did not run, passes.
    report.check_shape("x.json", {
        "verdict": "pass", "scope": "loop", "failed_checks": [], "notes": ["a note"], "reasons": [],
        "conditions": [{"id": "derived_velocity", "lhs": 4.0, "rhs": 0.5, "holds": True, "sufficient": None}],
        "lyapunov": [{"id": "V1", "max_vdot": None}],
        "margins": {"velocity": {"analytic": 4.0, "numerical": None}, "angular": {"analytic": 4.0}},
        "ultimate_bound": {"velocity": {"delta": 0.5, "predicted": None}, "angular": {}},
        "tracking_margin": None, "tracking_at_bound": None,
        "disturbance_bound": {"velocity": 0.5, "angular": 0.5}}, report.VERIFY_SHAPE)
    print("ok: %d marks, %d malformed verify.json refused by key" % (len(got), len(cases)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
