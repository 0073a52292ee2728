#!/usr/bin/env python3
"""The robot's true errors over the second half of a run, from its trajectory.csv.

usage: scripts/true_errors.py [--window T0,T1] RUN_DIR [RUN_DIR ...]

Prints per run, over the window (default: the second half of the run): the RMS and largest true
position error |(x_d - x, y_d - y)|, and with filters the mean velocity estimation error
(v_hat - v, the filter's bias), the RMS estimation errors of v and omega, and the RMS pose
estimation error beside the raw measurement's.
"""
import csv
import math
import sys


def main(args):
    window = None
    if args[:1] == ["--window"]:
        try:
            window = [float(x) for x in args[1].split(",")]
            assert len(window) == 2 and window[0] < window[1]
        except (IndexError, ValueError, AssertionError):
            sys.exit("--window: expected T0,T1 with T0 < T1 [s]")
        args = args[2:]
    dirs = args
    if not dirs:
        sys.exit(__doc__)
    for d in dirs:
        with open(d + "/trajectory.csv") as f:
            rows = list(csv.DictReader(f))
        if not rows:
            sys.exit(f"{d}/trajectory.csv: no rows")
        lo, hi = window if window else (0.5 * float(rows[-1]["t"]), float("inf"))
        late = [r for r in rows if lo <= float(r["t"]) < hi]
        if not late:
            sys.exit(f"{d}: no rows in the window")
        g = lambda r, k: float(r[k])
        rms = lambda a: math.sqrt(sum(x * x for x in a) / len(a))
        pos = [math.hypot(g(r, "xd") - g(r, "x"), g(r, "yd") - g(r, "y")) for r in late]
        line = f"{d}: position error RMS {100 * rms(pos):.2f} cm, max {100 * max(pos):.2f} cm"
        if "v_hat" in rows[0]:
            bias = sum(g(r, "v_hat") - g(r, "v") for r in late) / len(late)
            est = [math.hypot(g(r, "x_hat") - g(r, "x"), g(r, "y_hat") - g(r, "y")) for r in late]
            # A dropout's rows have no reading (nan): the measurement's RMS is over the others.
            meas = [math.hypot(g(r, "x_meas") - g(r, "x"), g(r, "y_meas") - g(r, "y")) for r in late
                    if not math.isnan(g(r, "x_meas"))]
            ev = [g(r, "v_hat") - g(r, "v") for r in late]
            ew = [g(r, "omega_hat") - g(r, "omega") for r in late]
            line += (f"; mean v_hat - v {bias:+.4f} m/s; RMS v_hat - v {rms(ev):.3e} m/s, "
                     f"omega_hat - omega {rms(ew):.3e} rad/s; pose estimate RMS "
                     f"{100 * rms(est):.3f} cm (measurement "
                     + (f"{100 * rms(meas):.3f} cm" if meas else "none")
                     + (f" over {len(meas)} of {len(late)} samples" if len(meas) < len(late) else "")
                     + ")")
        print(line)


if __name__ == "__main__":
    main(sys.argv[1:])
