#!/usr/bin/env python3
"""Acceptance-style check of `biotrack fit-model` on logs from an independent generator.

Plain Python (no biotrack code, no numpy). The plant, per channel (u_v = tau_l + tau_r,
u_w = tau_r - tau_l, g_v = 1/(m r), g_w = l/(I r)):  x' = g u - b x + d, the torque of row k
held over [t_(k-1), t_k] and integrated in closed form, process noise N(0, W) once per sample,
measurements x + N(0, N). The torques are sums of sinusoids (no steps: a different excitation
from the C++ tests').

  python3 scripts/model_fit_check.py check BIOTRACK_BINARY WORKDIR SEED...
      another robot (m 12, I 0.5, l 0.3, r 0.1, friction [0.4, 0.8], bias [0.2, -0.1]),
      dt 0.02 s, 20 000 samples; fits each seed's log and prints every quantity's relative
      error (%) and |error| / standard error, and the share inside 1.96 standard errors.
  python3 scripts/model_fit_check.py log OUT.csv [--mass M --inertia I --half-track L
      --wheel-radius R --friction BV,BW --bias DV,DW --process-cov WV,WW --meas-cov NV,NW
      --samples N --dt DT --seed S --amplitude A --pairing documented|read-commanded]
      writes one log of the given plant (default: the paper robot's geometry, m 6, I 0.13,
      friction [0.3, 0.5], bias [0.2, -0.1]).
"""
import argparse, math, os, random, re, subprocess, sys


def write_log(path, mass, inertia, half_track, wheel_radius, friction, bias, wcov, ncov,
              samples, dt, seed, amplitude, pairing="documented"):
    rng = random.Random(seed)
    if os.path.dirname(path):
        os.makedirs(os.path.dirname(path), exist_ok=True)
    gain = [1.0 / (mass * wheel_radius), half_track / (inertia * wheel_radius)]
    # accelerations up to about `amplitude` m/s^2 and 2 amplitude rad/s^2
    amp = [amplitude / gain[0], 2.0 * amplitude / gain[1]]
    freqs = [[0.31, 1.3, 3.7], [0.23, 0.9, 2.9]]
    phases = [[rng.uniform(0, 2 * math.pi) for _ in range(3)] for _ in range(2)]
    x = [0.2, 0.0]
    rows = []
    if True:
        u = [0.0, 0.0]
        for k in range(samples):
            t = k * dt
            if k:
                # the torque held over [t_(k-1), t_k], chosen at t_(k-1)
                tp = (k - 1) * dt
                u = [amp[c] * sum(math.sin(w * tp + p) for w, p in zip(freqs[c], phases[c])) / 3.0
                     for c in range(2)]
                for c in range(2):
                    b = friction[c]
                    a = math.exp(-b * dt)
                    hold = (1.0 - a) / b if b != 0.0 else dt
                    x[c] = a * x[c] + hold * (gain[c] * u[c] + bias[c]) + rng.gauss(0.0, math.sqrt(wcov[c]))
            tl, tr = 0.5 * (u[0] - u[1]), 0.5 * (u[0] + u[1])
            z = [x[c] + rng.gauss(0.0, math.sqrt(ncov[c])) for c in range(2)]
            rows.append([t, tl, tr, z[0], z[1]])
    if pairing == "read-commanded":
        # Each row pairs the measurement read at t_k with the torque commanded then, which is
        # held over [t_k, t_(k+1)]: the documented log's torques one row up (fit-model's
        # input delay 1).
        rows = [[r[0], n[1], n[2], r[3], r[4]] for r, n in zip(rows, rows[1:])]
    with open(path, "w") as f:
        f.write("t,tau_l,tau_r,v_meas,omega_meas\n")
        for t, tl, tr, z0, z1 in rows:
            f.write(f"{t!r},{tl!r},{tr!r},{z0!r},{z1!r}\n")


CHECK = dict(mass=12.0, inertia=0.5, half_track=0.3, wheel_radius=0.1, friction=[0.4, 0.8],
             bias=[0.2, -0.1], wcov=[3e-5, 1e-4], ncov=[2e-4, 5e-4])


def read_model(path):
    import yaml  # python3-yaml
    with open(path) as f:
        return yaml.safe_load(f)


def check(binary, work, seeds):
    os.makedirs(work, exist_ok=True)
    c = CHECK
    with open(f"{work}/robot.yaml", "w") as f:
        # the user's belief: 25 % off in mass and inertia, no friction, no bias
        f.write("robot: {mass: %r, inertia: %r, half_track: %r, wheel_radius: %r}\n"
                % (1.25 * c["mass"], 0.75 * c["inertia"], c["half_track"], c["wheel_radius"]))
    inside = total = 0
    worst_rel = {}
    worst_z = 0.0
    for seed in seeds:
        log = f"{work}/log_{seed}.csv"
        write_log(log, c["mass"], c["inertia"], c["half_track"], c["wheel_radius"], c["friction"],
                  c["bias"], c["wcov"], c["ncov"], 20000, 0.02, seed, 1.5)
        out = f"{work}/fit_{seed}"
        p = subprocess.run([binary, "fit-model", log, "--config", f"{work}/robot.yaml", "-q",
                            "--out", out], capture_output=True, text=True)
        if p.returncode != 0:
            print(f"seed {seed}: exit {p.returncode}: {p.stdout}{p.stderr}")
            continue
        m = read_model(f"{out}/model.yaml")
        se = m["standard_errors"]
        rows = [("mass", m["robot"]["mass"], se["robot.mass"], c["mass"]),
                ("inertia", m["robot"]["inertia"], se["robot.inertia"], c["inertia"])]
        for i, ch in enumerate(("v", "w")):
            rows += [("friction_" + ch, m["robot"]["viscous_friction"][i], se["robot.viscous_friction"][i], c["friction"][i]),
                     ("bias_" + ch, m["robot"]["accel_bias"][i], se["robot.accel_bias"][i], c["bias"][i]),
                     ("W_" + ch, m["noise"]["velocity"]["process_cov"][i], se["noise.velocity.process_cov"][i], c["wcov"][i]),
                     ("N_" + ch, m["noise"]["velocity"]["meas_cov"][i], se["noise.velocity.meas_cov"][i], c["ncov"][i])]
        line = [f"delay {m['fit']['input_delay']}"]
        for name, est, s, truth in rows:
            rel = 100.0 * abs(est - truth) / abs(truth)
            z = abs(est - truth) / s
            worst_rel[name] = max(worst_rel.get(name, 0.0), rel)
            worst_z = max(worst_z, z)
            inside += z < 1.96
            total += 1
            line.append(f"{name} {rel:.2f}% {z:.2f}se")
        print(f"seed {seed} ({m['fit']['seconds']:.3f} s): " + ", ".join(line))
    print("worst relative error: " + ", ".join(f"{k} {v:.2f}%" for k, v in worst_rel.items()))
    print(f"worst |error|/se {worst_z:.2f}; inside 1.96 se: {inside}/{total}")


def pair(s):
    a = [float(x) for x in s.split(",")]
    if len(a) != 2:
        raise argparse.ArgumentTypeError("expected two numbers a,b")
    return a


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "check":
        if len(sys.argv) < 5:
            sys.exit(__doc__)
        check(sys.argv[2], sys.argv[3], [int(s) for s in sys.argv[4:]])
        return
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=["log"])
    ap.add_argument("out")
    ap.add_argument("--mass", type=float, default=6.0)
    ap.add_argument("--inertia", type=float, default=0.13)
    ap.add_argument("--half-track", type=float, default=1.0)
    ap.add_argument("--wheel-radius", type=float, default=0.5)
    ap.add_argument("--friction", type=pair, default=[0.3, 0.5])
    ap.add_argument("--bias", type=pair, default=[0.2, -0.1])
    ap.add_argument("--process-cov", type=pair, default=[1.5e-4, 1e-4])
    ap.add_argument("--meas-cov", type=pair, default=[1.5e-4, 1e-4])
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--dt", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--amplitude", type=float, default=1.5)
    ap.add_argument("--pairing", choices=["documented", "read-commanded"], default="documented",
                    help="documented: row k's torques held over [t_(k-1), t_k]; read-commanded: "
                         "each row's torque is the one commanded at its measurement, held over "
                         "[t_k, t_(k+1)]")
    a = ap.parse_args()
    write_log(a.out, a.mass, a.inertia, a.half_track, a.wheel_radius, a.friction, a.bias,
              a.process_cov, a.meas_cov, a.samples, a.dt, a.seed, a.amplitude, a.pairing)


if __name__ == "__main__":
    main()
