#!/usr/bin/python3
"""The C ABI of libbiotrack_runtime.so through ctypes, against sampled `biotrack simulate` runs.

Usage: runtime_ctypes_test.py BIOTRACK_BINARY LIBBIOTRACK_RUNTIME WORK_DIR

For each config below (another robot, B != D neurons, references no other test uses; one run
noisy with ASIF + AESIF in the loop) the run is simulated in sampled mode and exported to JSON;
then, with nothing but trajectory.csv and the JSON file:
  1. step() fed each row's measurement (on the JSON file, and the same on the ROS 2 file) (the *_meas columns when estimation is on, else the
     true state the controller saw) reproduces every wheel torque to 1e-12 N m (the same code
     in the same order: the difference is expected to be exactly 0);
  2. step_desired() fed the desired motion computed here from the reference's formula (an
     independent implementation of the paper's eqs. 10-11) gives the same torques to 1e-12
     (only rounding in the desired motion differs, ~1e-16 relative);
  3. a NaN measurement injected mid-run is refused with a nonzero status, the torque it returns
     is the previous command, and every torque after it is still the recorded one.
Only the standard library is used (Debian's /usr/bin/python3 has no numpy requirement here).
"""
import csv
import ctypes
import math
import os
import subprocess
import sys

TOL = 1e-12  # N m; see the docstring

BIOTRACK, LIBRARY, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(WORK, exist_ok=True)

OTHER_ROBOT = "robot: {mass: 12.5, inertia: 0.43, half_track: 0.21, wheel_radius: 0.075, torque_limit: 3.5}\n"

# (name, config text, reference(t) -> (x, dx, ddx, dddx, y, dy, ddy, dddy))
def figure_eight(cx, cy, ax, ay, w, phi):
    def ref(t):
        a = w * t + phi
        s1, c1, s2, c2 = math.sin(a), math.cos(a), math.sin(2 * a), math.cos(2 * a)
        return (cx + ax * s1, ax * w * c1, -ax * w * w * s1, -ax * w ** 3 * c1,
                cy + ay * s2, 2 * ay * w * c2, -4 * ay * w * w * s2, -8 * ay * w ** 3 * c2)
    return ref

def circle(cx, cy, r, w, phi):
    def ref(t):
        a = w * t + phi
        s, c = math.sin(a), math.cos(a)
        return (cx + r * c, -r * w * s, -r * w * w * c, r * w ** 3 * s,
                cy + r * s, r * w * c, -r * w * w * s, -r * w ** 3 * c)
    return ref

CASES = [
    ("bb_bsmc_figure_eight",
     OTHER_ROBOT +
     "reference: {type: figure_eight, center: [0.7, -0.4], size: [2.3, 1.1], angular_rate: 0.37, phase: 0.9}\n"
     "initial_state: {x: 0.3, y: -0.2, theta: 0.4, v: 0.1, omega: 0.0}\n"
     "controller:\n"
     "  kinematic: {law: bioinspired, k1: 1.7, k2: 2.2, k3: 3.1, neuron1: {A: 3.0, B: 1.5, D: 0.8},\n"
     "              neuron2: {A: 5.0, B: 0.9, D: 2.4}, ramp_time_constant: 0.3}\n"
     "  dynamic: {law: bioinspired_smc, k4: 2.5, k5: 3.5, neuron4: {A: 7.0, B: 3.0, D: 5.0},\n"
     "            neuron5: {A: 9.0, B: 6.0, D: 2.5}}\n"
     "simulation: {mode: sampled, duration: 6.0, sample_time: 0.02}\n",
     figure_eight(0.7, -0.4, 2.3, 1.1, 0.37, 0.9)),
    ("noisy_asif_aesif_circle",
     OTHER_ROBOT +
     "reference: {type: circle, center: [-1.0, 2.0], radius: 1.8, angular_rate: -0.45, phase: 0.3}\n"
     "initial_state: {x: 0.5, y: 2.1, theta: -1.2, v: 0.0, omega: 0.0}\n"
     "controller:\n"
     "  kinematic: {law: bioinspired, k1: 1.2, k2: 1.9, k3: 2.6, neuron1: {A: 4.0, B: 2.5, D: 1.0},\n"
     "              neuron2: {A: 4.5, B: 1.2, D: 3.0}, neuron2_input: e3}\n"
     "  dynamic: {law: bioinspired_smc, k4: 1.5, k5: 2.0, neuron4: {A: 8.0, B: 2.0, D: 6.0},\n"
     "            neuron5: {A: 6.0, B: 5.0, D: 3.0}}\n"
     "simulation: {mode: sampled, duration: 5.0, sample_time: 0.01}\n"
     "noise:\n"
     "  velocity: {process_cov: [2.0e-4, 1.0e-4], meas_cov: [3.0e-4, 2.0e-4]}\n"
     "  pose: {process_cov: [2.0e-6, 3.0e-6, 1.0e-6], meas_cov: [4.0e-6, 2.0e-6, 3.0e-6]}\n"
     "estimation:\n"
     "  velocity_filter: {type: asif}\n"
     "  pose_filter: {type: aesif}\n"
     "seed: 77\n",
     circle(-1.0, 2.0, 1.8, -0.45, 0.3)),
    ("cb_smc_backward_difference",
     OTHER_ROBOT +
     "reference: {type: figure_eight, center: [0.0, 0.0], size: [1.5, 0.7], angular_rate: 0.5, phase: 0.2}\n"
     "initial_state: {x: -0.1, y: 0.05, theta: 0.2, v: 0.0, omega: 0.0}\n"
     "controller:\n"
     "  kinematic: {law: backstepping, k1: 2.0, k2: 3.0, k3: 4.0}\n"
     "  dynamic: {law: smc, C4: 3.0, C5: 4.0, phi4: 0.2, phi5: 0.3}\n"
     "simulation: {mode: sampled, duration: 4.0, sample_time: 0.01, reference_derivative: backward_difference}\n",
     figure_eight(0.0, 0.0, 1.5, 0.7, 0.5, 0.2)),
]


def desired_motion(sample):
    """Paper eqs. 10-11 from the reference's derivatives."""
    x, dx, ddx, dddx, y, dy, ddy, dddy = sample
    v2 = dx * dx + dy * dy
    v = math.sqrt(v2)
    omega = (dx * ddy - dy * ddx) / v2
    v_dot = (dx * ddx + dy * ddy) / v
    omega_dot = (dx * dddy - dy * dddx) / v2 - 2.0 * omega * v_dot / v
    return [x, y, math.atan2(dy, dx), v, omega, v_dot, omega_dot]


lib = ctypes.CDLL(LIBRARY)
lib.biotrack_controller_create.restype = ctypes.c_void_p
lib.biotrack_controller_create.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
lib.biotrack_controller_destroy.argtypes = [ctypes.c_void_p]
lib.biotrack_controller_period.restype = ctypes.c_double
lib.biotrack_controller_period.argtypes = [ctypes.c_void_p]
Vec5, Vec7, Vec2 = ctypes.c_double * 5, ctypes.c_double * 7, ctypes.c_double * 2
lib.biotrack_controller_step.argtypes = [ctypes.c_void_p, ctypes.c_double, Vec5, Vec2]
lib.biotrack_controller_step_desired.argtypes = [ctypes.c_void_p, ctypes.c_double, Vec5, Vec7, Vec2]

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def create(path):
    err = ctypes.create_string_buffer(1024)
    c = lib.biotrack_controller_create(path.encode(), err, len(err))
    if not c:
        sys.exit("create failed: " + err.value.decode())
    return c


for name, text, reference in CASES:
    d = os.path.join(WORK, name)
    os.makedirs(d, exist_ok=True)
    cfg = os.path.join(d, "config.yaml")
    with open(cfg, "w") as f:
        f.write(text)
    subprocess.run([BIOTRACK, "simulate", cfg, "--out", os.path.join(d, "run"), "--quiet"], check=True)
    deploy = os.path.join(d, "deploy.json")
    subprocess.run([BIOTRACK, "export", cfg, "--format", "json", "--out", deploy, "--quiet"], check=True)
    ros = os.path.join(d, "deploy.yaml")  # the ROS 2 file builds the same controller
    subprocess.run([BIOTRACK, "export", cfg, "--format", "ros2", "--out", ros, "--quiet"], check=True)
    with open(os.path.join(d, "run", "trajectory.csv")) as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    noisy = "x_meas" in rows[0]
    cols = ["x_meas", "y_meas", "theta_meas", "v_meas", "omega_meas"] if noisy else \
           ["x", "y", "theta", "v", "omega"]

    c, cd, cn, cr = create(deploy), create(deploy), create(deploy), create(ros)
    check(abs(lib.biotrack_controller_period(c) - (rows[1]["t"] - rows[0]["t"])) < 1e-12,
          name + ": period")
    tau, tau_d, tau_n, tau_r = Vec2(), Vec2(), Vec2(), Vec2()
    worst = worst_d = 0.0
    k_nan = len(rows) // 2
    for k, r in enumerate(rows):
        z = Vec5(*[r[c_] for c_ in cols])
        check(lib.biotrack_controller_step(c, r["t"], z, tau) == 0, f"{name}: step {k} status")
        worst = max(worst, abs(tau[0] - r["tau_l"]), abs(tau[1] - r["tau_r"]))
        lib.biotrack_controller_step(cr, r["t"], z, tau_r)
        check((tau_r[0], tau_r[1]) == (tau[0], tau[1]), f"{name}: ROS 2 file, step {k}")
        des = Vec7(*desired_motion(reference(r["t"])))
        check(lib.biotrack_controller_step_desired(cd, r["t"], z, des, tau_d) == 0,
              f"{name}: step_desired {k} status")
        worst_d = max(worst_d, abs(tau_d[0] - r["tau_l"]), abs(tau_d[1] - r["tau_r"]))
        if k == k_nan:  # a NaN sample between two good ones, at a time between them
            bad = [r[c_] for c_ in cols]
            bad[k % 5] = float("nan")
            prev = (tau_n[0], tau_n[1])
            t_bad = r["t"] - 0.5 * (r["t"] - rows[k - 1]["t"])
            status = lib.biotrack_controller_step(cn, t_bad, Vec5(*bad), tau_n)
            check(status != 0, f"{name}: NaN measurement refused (status {status})")
            check((tau_n[0], tau_n[1]) == prev, f"{name}: refused step holds the previous torque")
        check(lib.biotrack_controller_step(cn, r["t"], z, tau_n) == 0, f"{name}: step {k} after NaN")
        if k >= k_nan:
            check(abs(tau_n[0] - r["tau_l"]) <= TOL and abs(tau_n[1] - r["tau_r"]) <= TOL,
                  f"{name}: torque {k} after the NaN")
    print(f"{name}: {len(rows)} samples, noisy={noisy}, max |tau - recorded| = {worst:.3g} (step), "
          f"{worst_d:.3g} (step_desired)")
    check(worst <= TOL, f"{name}: step reproduces the torques ({worst})")
    check(worst_d <= TOL, f"{name}: step_desired reproduces the torques ({worst_d})")
    for h in (c, cd, cn, cr):
        lib.biotrack_controller_destroy(h)

# A file without a reference serves step_desired and refuses step with a clear status.
noref = os.path.join(WORK, "noref.json")
with open(os.path.join(WORK, CASES[0][0], "deploy.json")) as f:
    import json
    j = json.load(f)
del j["parameters"]["reference"]
with open(noref, "w") as f:
    json.dump(j, f)
c = create(noref)
tau = Vec2()
status = lib.biotrack_controller_step(c, 0.0, Vec5(0, 0, 0, 0, 0), tau)
lib.biotrack_status_text.restype = ctypes.c_char_p
check(status == 5 and b"reference" in lib.biotrack_status_text(status), "no reference: step refused")
check(lib.biotrack_controller_step_desired(c, 0.0, Vec5(0, 0, 0, 0, 0), Vec7(1, 0, 0, 1, 0, 0, 0), tau) == 0,
      "no reference: step_desired served")
# A dropout through step_available: the first step needs both groups; later a step with only
# the pose (the velocity's entries unread, NaN here) is served, and desired NULL follows the
# reference (here: none, so it is refused as step would be).
lib.biotrack_controller_step_available.argtypes = [ctypes.c_void_p, ctypes.c_double, Vec5,
                                                   ctypes.c_int, ctypes.c_void_p, Vec2]
lib.biotrack_controller_reset(c)
check(lib.biotrack_controller_step_available(c, 0.0, Vec5(0, 0, 0, 0, 0), 1,
                                             ctypes.cast(Vec7(1, 0, 0, 1, 0, 0, 0), ctypes.c_void_p), tau) == 10,
      "step_available: first step without the velocity refused (BIOTRACK_NO_MEASUREMENT)")
check(b"first step" in lib.biotrack_status_text(10), "status 10 has its text")
check(lib.biotrack_controller_step_desired(c, 0.0, Vec5(0, 0, 0, 0, 0), Vec7(1, 0, 0, 1, 0, 0, 0), tau) == 0,
      "the first full step (step_desired) served")
check(lib.biotrack_controller_step_available(c, 0.005, Vec5(0, 0, 0, 0, 0), 4, None, tau) == 7,
      "step_available: unknown bits of available are a bad argument")
nan = float("nan")
check(lib.biotrack_controller_step_available(c, 0.01, Vec5(0.01, 0, 0, nan, nan), 1,
                                             ctypes.cast(Vec7(1, 0, 0, 1, 0, 0, 0), ctypes.c_void_p), tau) == 0,
      "step_available: a pose-only step served, the missing velocity not read")
check(lib.biotrack_controller_step_available(c, 0.02, Vec5(0.02, 0, 0, 0, 0), 3, None, tau) == 5,
      "step_available: desired NULL follows the (missing) reference")
# Beyond the measurement range (the file's default here): refused with its own statuses, and
# the torque of the last accepted step held.
held = (tau[0], tau[1])
check(lib.biotrack_controller_step_desired(c, 0.03, Vec5(1e20, 0, 0, 0, 0), Vec7(1, 0, 0, 1, 0, 0, 0), tau) == 11
      and (tau[0], tau[1]) == held, "x = 1e20: refused (BIOTRACK_IMPLAUSIBLE_MEASUREMENT), torque held")
check(lib.biotrack_controller_step_desired(c, 0.03, Vec5(0.03, 0, 0, 0, 0), Vec7(1, 0, 0, 1e20, 0, 0, 0), tau) == 12,
      "v_d = 1e20: refused (BIOTRACK_IMPLAUSIBLE_DESIRED)")
check(b"measurement_range" in lib.biotrack_status_text(11) and
      b"measurement_range" in lib.biotrack_status_text(12), "statuses 11 and 12 have their texts")
check(lib.biotrack_status_text(13) == b"unknown status", "status 13 is unknown")
lib.biotrack_controller_destroy(c)

# A bad file: NULL and a message naming the file.
err = ctypes.create_string_buffer(512)
check(not lib.biotrack_controller_create(b"/nonexistent/deploy.json", err, len(err)) and
      b"/nonexistent/deploy.json" in err.value, "bad file: NULL and a message naming it")

if failures:
    sys.exit(f"{len(failures)} failures")
print("ok")
