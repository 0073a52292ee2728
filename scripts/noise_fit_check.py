#!/usr/bin/env python3
"""Acceptance-style check of `biotrack fit-noise` on logs from an independent generator.

Plain Python (no biotrack code, no numpy): another robot (m 12, I 0.5, l 0.3, r 0.1), dt 0.02 s,
20 000 samples, W and N a factor 5 to 40 apart. For each seed it writes both logs, fits them
with MLE and ALS, and prints the relative error (%) and |error| / stderr of every diagonal entry.

  python3 scripts/noise_fit_check.py BIOTRACK_BINARY WORKDIR SEED...
"""
import math, os, random, re, subprocess, sys

N_SAMPLES, DT = 20000, 0.02
ROBOT = dict(mass=12.0, inertia=0.5, half_track=0.3, wheel_radius=0.1)
TRUTH = {"velocity": ([4e-4, 3e-3], [2e-3, 2e-4]),
         "pose": ([1e-7, 5e-8, 2e-7], [1e-6, 2e-6, 1e-6])}


def generate(work, seed):
    rng = random.Random(seed)
    g = lambda var: rng.gauss(0.0, math.sqrt(var))
    m, I, l, r = (ROBOT[k] for k in ("mass", "inertia", "half_track", "wheel_radius"))
    (wq, nq), (wp, np_) = TRUTH["velocity"], TRUTH["pose"]
    with open(f"{work}/velocity_{seed}.csv", "w") as f:
        f.write("t,tau_l,tau_r,v_meas,omega_meas\n")
        v, w = 0.3, 0.0
        for k in range(N_SAMPLES):
            t = k * DT
            tl = 0.8 * math.sin(0.3 * t) + 0.3 * math.sin(1.7 * t + 1)
            tr = 0.8 * math.cos(0.21 * t) - 0.2 * math.sin(2.9 * t)
            if k:  # row k's torques act over [t_{k-1}, t_k]
                v += DT * (tl + tr) / (m * r) + g(wq[0])
                w += DT * l * (tr - tl) / (I * r) + g(wq[1])
            f.write(f"{t!r},{tl!r},{tr!r},{v + g(nq[0])!r},{w + g(nq[1])!r}\n")
    with open(f"{work}/pose_{seed}.csv", "w") as f:
        f.write("t,v,omega,x_meas,y_meas,theta_meas\n")
        x, y, th = 1.0, -2.0, 0.5
        for k in range(N_SAMPLES):
            t = k * DT
            v = 0.8 + 0.3 * math.sin(0.1 * t)
            w = 0.3 * math.sin(0.05 * t) + 0.05
            if k:  # row k's (v, omega) predict from t_{k-1} to t_k
                x, y, th = (x + v * math.cos(th) * DT + g(wp[0]),
                            y + v * math.sin(th) * DT + g(wp[1]), th + w * DT + g(wp[2]))
            f.write(f"{t!r},{v!r},{w!r},{x + g(np_[0])!r},{y + g(np_[1])!r},{th + g(np_[2])!r}\n")


def values(text, key):
    return [float(x) for x in re.search(r"^" + key + r": \[(.*)\]$", text, re.M).group(1).split(",")]


def main():
    binary, work, seeds = sys.argv[1], sys.argv[2], sys.argv[3:]
    os.makedirs(work, exist_ok=True)
    with open(f"{work}/robot.yaml", "w") as f:
        f.write("robot: {" + ", ".join(f"{k}: {v}" for k, v in ROBOT.items()) + "}\n")
    for seed in seeds:
        generate(work, int(seed))
        for model in ("velocity", "pose"):
            for method in ("mle", "als"):
                out = f"{work}/fit_{model}_{seed}_{method}"
                subprocess.run([binary, "fit-noise", f"{work}/{model}_{seed}.csv", "--model", model,
                                "--method", method, "--config", f"{work}/robot.yaml", "-q",
                                "--out", out], check=True)
                y = open(out + "/noise.yaml").read()
                est = values(y, "process_cov") + values(y, "meas_cov")
                se = values(y, "process_cov_stderr") + values(y, "meas_cov_stderr")
                truth = TRUTH[model][0] + TRUTH[model][1]
                rel = " ".join(f"{100 * abs(e - t) / t:5.1f}" for e, t in zip(est, truth))
                z = " ".join(f"{abs(e - t) / s:4.2f}" for e, t, s in zip(est, truth, se))
                print(f"seed {seed} {model:8s} {method}: rel err % (W.., N..) {rel} | err/se {z}")


if __name__ == "__main__":
    main()
