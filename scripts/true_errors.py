#!/usr/bin/env python3
"""The robot's true errors over the second half of a run, from its trajectory.csv.

usage: scripts/true_errors.py RUN_DIR [RUN_DIR ...]

Prints per run: the RMS and largest true position error |(x_d - x, y_d - y)|, and with filters
the mean velocity estimation error (v_hat - v, the filter's bias) and the RMS pose estimation
error beside the raw measurement's.
"""
import csv
import math
import sys


def main(dirs):
    if not dirs:
        sys.exit(__doc__)
    for d in dirs:
        with open(d + "/trajectory.csv") as f:
            rows = list(csv.DictReader(f))
        if not rows:
            sys.exit(f"{d}/trajectory.csv: no rows")
        half = 0.5 * float(rows[-1]["t"])
        late = [r for r in rows if float(r["t"]) >= half]
        g = lambda r, k: float(r[k])
        rms = lambda a: math.sqrt(sum(x * x for x in a) / len(a))
        pos = [math.hypot(g(r, "xd") - g(r, "x"), g(r, "yd") - g(r, "y")) for r in late]
        line = f"{d}: position error RMS {100 * rms(pos):.2f} cm, max {100 * max(pos):.2f} cm"
        if "v_hat" in rows[0]:
            bias = sum(g(r, "v_hat") - g(r, "v") for r in late) / len(late)
            est = [math.hypot(g(r, "x_hat") - g(r, "x"), g(r, "y_hat") - g(r, "y")) for r in late]
            meas = [math.hypot(g(r, "x_meas") - g(r, "x"), g(r, "y_meas") - g(r, "y")) for r in late]
            line += (f"; mean v_hat - v {bias:+.4f} m/s; pose estimate RMS {100 * rms(est):.3f} cm"
                     f" (measurement {100 * rms(meas):.3f} cm)")
        print(line)


if __name__ == "__main__":
    main(sys.argv[1:])
