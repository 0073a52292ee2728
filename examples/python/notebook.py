# %% [markdown]
# # biotrack from Python: simulate, plot, tune with scipy, an ask/tell search
#
# A notebook-style script (the `# %%` cells open as a notebook in VS Code / Jupytext). Run it
# from the source root after building:
#
#     PYTHONPATH=build/python /usr/bin/python3 examples/python/notebook.py
#
# It writes its figures and its small tuning problem into runs/notebook/ (or the folder given as
# the first argument).

# %%
import pathlib
import sys
import time

import numpy as np

import biotrack

ROOT = pathlib.Path(__file__).resolve().parents[2]
OUT = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "runs/notebook"
OUT.mkdir(parents=True, exist_ok=True)
CIRCLE = ROOT / "configs/paper/circle_bb_bsmc.yaml"

# %% [markdown]
# ## 1. Simulate the paper's circle, then with a stiffer torque law
# `overrides` are the command's `--set`: dotted keys of the config.

# %%
paper = biotrack.simulate(CIRCLE)
stiff = biotrack.simulate(CIRCLE, {"controller.dynamic.k4": 4.0, "controller.dynamic.k5": 4.0})
for name, run in (("paper", paper), ("k4 = k5 = 4", stiff)):
    m = run.metrics
    print(f"{name:12s} status {run.status}  ISE e1 {m['ise']['e1']:.4g} e2 {m['ise']['e2']:.4g} "
          f"e3 {m['ise']['e3']:.4g}  max |tau| {max(m['max_abs']['tau_l'], m['max_abs']['tau_r']):.3g}")

# %% [markdown]
# ## 2. Plot: the path in the plane and the tracking errors

# %%
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    plt = None
    print("matplotlib is absent: no figures")

if plt is not None:
    tr = paper.trajectory
    fig, (ax_xy, ax_e) = plt.subplots(1, 2, figsize=(10, 4))
    ax_xy.plot(tr["xd"], tr["yd"], "k--", label="reference")
    ax_xy.plot(tr["x"], tr["y"], label="paper gains")
    ax_xy.plot(stiff.trajectory["x"], stiff.trajectory["y"], label="k4 = k5 = 4")
    ax_xy.set_aspect("equal")
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.legend()
    for c in ("e1", "e2", "e3"):
        ax_e.plot(tr["t"], tr[c], label=c)
    ax_e.set_xlabel("t [s]")
    ax_e.set_ylabel("tracking error")
    ax_e.legend()
    fig.tight_layout()
    fig.savefig(OUT / "circle.png", dpi=100)
    print(f"wrote {OUT / 'circle.png'}")

# %% [markdown]
# ## 3. Tune two gains with scipy on `evaluate`'s cost and gradient
# A small problem: k1 and k4 on a 5 s circle under a constant disturbance; the cost is the ISE
# of the three errors. `Problem` keeps the problem loaded; `evaluate(..., gradient=True)` gives
# dJ/dk from CVODES forward sensitivities, which `jac=True` hands to scipy.

# %%
problem_file = OUT / "two_gains.yaml"
problem_file.write_text(f"""base: {CIRCLE}
scenarios:
  - name: circle
    set: {{simulation.duration: 5.0, disturbance: {{type: constant, value: [0.5, 0.2]}}}}
parameters:
  controller.kinematic.k1: [0.2, 5.0]
  controller.dynamic.k4: [0.2, 5.0]
objective: {{ise: {{e1: 1.0, e2: 1.0, e3: 1.0}}}}
constraints:
  max_torque: 30.0
optimizer: {{algorithm: auto, max_evaluations: 80, seed: 1}}
""")
problem = biotrack.Problem(problem_file)
print("parameters:", problem.parameters, "base:", problem.base)

try:
    from scipy.optimize import minimize
except ImportError:
    minimize = None
    print("scipy is absent: skipping the scipy search")

if minimize is not None:
    def cost_and_gradient(x):
        e = problem.evaluate(x, gradient=True)
        return e["cost"], problem.vector(e["gradient"])

    def torque_slack(x):  # >= 0 where the smooth torque maximum is within its limit
        e = problem.evaluate(x, gradient=True, smooth=True)
        return e["limits"]["max_torque"] - e["smooth_constraints"]["max_torque"]

    def torque_slack_jac(x):
        e = problem.evaluate(x, gradient=True)
        return -problem.vector(e["constraint_gradients"]["max_torque"])

    start = time.perf_counter()
    res = minimize(cost_and_gradient, problem.base, jac=True, method="SLSQP",
                   bounds=problem.bounds,
                   constraints=[{"type": "ineq", "fun": torque_slack, "jac": torque_slack_jac}])
    print(f"scipy SLSQP: cost {res.fun:.6g} at {dict(zip(problem.parameters, res.x.round(4)))} "
          f"({res.nfev} evaluations, {time.perf_counter() - start:.1f} s)")
    tuned = biotrack.tune(problem_file)
    print(f"biotrack tune: cost {tuned['final_cost']:.6g} ({tuned['evaluations']} evaluations)")

# %% [markdown]
# ## 4. An Optuna-style ask/tell loop over `evaluate`
# With Optuna installed the study asks for trials and is told their costs; without it the same
# loop runs with random proposals (PyPI may be out of reach).

# %%
try:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(sampler=optuna.samplers.TPESampler(seed=1))

    def ask():
        trial = study.ask()
        return trial, [trial.suggest_float(k, lo, hi)
                       for k, lo, hi in zip(problem.parameters, problem.lower, problem.upper)]

    def tell(trial, value):
        study.tell(trial, value)
except ImportError:
    rng = np.random.default_rng(1)

    def ask():
        return None, rng.uniform(problem.lower, problem.upper)

    def tell(trial, value):
        pass

best = (np.inf, None)
for _ in range(20):
    trial, x = ask()
    e = problem.evaluate(x)
    # An infeasible point is told a penalised cost, as a sampler without constraints needs.
    value = e["cost"] if e["feasible"] else e["cost"] + 1e3
    tell(trial, value)
    if value < best[0]:
        best = (value, np.asarray(x))
print(f"ask/tell: best cost {best[0]:.6g} at {dict(zip(problem.parameters, best[1].round(4)))}")

# %% [markdown]
# ## 5. Threads: the GIL is released while C++ runs

# %%
from concurrent.futures import ThreadPoolExecutor

long_run = {"simulation.duration": 200.0}
start = time.perf_counter()
for _ in range(2):
    biotrack.simulate(CIRCLE, long_run)
serial = time.perf_counter() - start
start = time.perf_counter()
with ThreadPoolExecutor(2) as pool:
    list(pool.map(lambda _: biotrack.simulate(CIRCLE, long_run), range(2)))
parallel = time.perf_counter() - start
print(f"two 200 s simulations: {serial:.2f} s one after the other, {parallel:.2f} s on two "
      f"threads ({serial / parallel:.2f}x)")
