"""biotrack: the bioinspired tracking controller of a differential-drive robot, from Python.

The functions run the same C++ code as the ``biotrack`` command and return what its files hold:

- ``simulate(config)`` -> ``Run`` (status, metrics of summary.json, trajectory.csv's columns as
  numpy arrays, the resolved config), like ``biotrack simulate``;
- ``evaluate(problem, params, gradient)`` -> the JSON object of ``biotrack evaluate``, plus each
  constraint's gradient; ``Problem`` keeps a problem loaded between evaluations (for scipy);
- ``tune(problem)`` -> tuning.json's object, like ``biotrack tune`` (its runs in this process,
  or on a dask.distributed cluster with ``client=``);
- ``verify(config, disturbance_bound=(dv, dw))`` -> verify.json's object;
- ``fit_noise(log, model="velocity")`` -> noise.yaml's mapping;
- ``fit_model(log, config)`` -> model.yaml's mapping, like ``biotrack fit-model``;
- ``export(config, format)`` -> the deployment file's text, like ``biotrack export``;
- ``campaign(config, samples=N)`` -> the summary.json of ``biotrack campaign`` + ``biotrack merge``
  (one process, one shard of several with ``shard=``, or a dask.distributed cluster with
  ``client=``); ``merge(folders, out=...)`` merges part files as ``biotrack merge``.

A config is a path (relative paths inside it resolve against its folder, as for the command) or
a dict in the config schema (relative paths against ``base_dir``, default the current folder).
``overrides`` is a dict of dotted keys, the command's ``--set``:
``{"controller.dynamic.k4": 2.0, "disturbance.type": "constant"}``.

Errors raise ``InputError`` (a ``ValueError``: a bad config, problem, log or argument; the
message names the file, key and line as the command's does) or ``SolverError`` (a
``RuntimeError``: a numerical library failed). A run that diverges is not an error: see
``Run.status``. The GIL is released while the C++ code runs, so threads run in parallel.

Example::

    import biotrack
    run = biotrack.simulate("configs/paper/circle_bb_bsmc.yaml",
                            overrides={"controller.dynamic.k4": 2.0})
    print(run.status, run.metrics["ise"]["e1"])
    t, x = run.trajectory["t"], run.trajectory["x"]
"""

from __future__ import annotations

import math as _math
import os as _os
import socket as _socket
import tempfile as _tempfile
import threading as _threading

import numpy as _np

from . import _core
from ._core import InputError, SolverError, StepRefused

__version__ = _core.__version__
git_revision = _core.git_revision

__all__ = [
    "InputError",
    "SolverError",
    "StepRefused",
    "Controller",
    "Run",
    "Problem",
    "simulate",
    "evaluate",
    "tune",
    "verify",
    "fit_noise",
    "fit_model",
    "export",
    "Filter",
    "campaign",
    "merge",
]


def _path_or_none(p):
    return None if p is None else _os.fspath(p)


def _seed(seed):
    if seed is None:
        return None
    if isinstance(seed, bool) or not hasattr(seed, "__index__") or not 0 <= seed.__index__() < 2**64:
        raise InputError(f"seed: expected a whole number in [0, 2^64), found {seed!r}")
    return seed.__index__()


def _count(value, name):
    if value is None:
        return None
    if isinstance(value, bool) or not hasattr(value, "__index__") or not 0 <= value.__index__() < 2**64:
        raise InputError(f"{name}: expected a whole number >= 0, found {value!r}")
    return value.__index__()


def _base_dir(base_dir):
    return "" if base_dir is None else _os.fspath(base_dir)


class Run:
    """The result of ``simulate``: what ``biotrack simulate --out DIR`` writes, in memory.

    Attributes:
        status: "ok", "diverged", "integrator_failed" or "controller_refused" (summary.json's
            ``status``).
        message: why a run that is not ok ended ("" when ok).
        metrics: summary.json's ``metrics`` (``ise``, ``iae``, ``final_error``, ``max_abs``,
            ``max_step``, ``torque_total_variation``, ``control_energy``, ``samples``), of the
            true errors (with ``estimation``, the plant's state against the reference).
        metrics_perceived: with ``estimation``, summary.json's ``metrics_perceived``
            (``ise``, ``iae``, ``final_error`` of the errors the controller perceived from its
            filters' estimates, the ``e1_hat`` .. ``e5_hat`` columns); None without.
        summary: the whole summary.json object (status, end_time, metrics, solver, ...).
        trajectory: trajectory.csv as a dict: column name -> numpy float64 array, in the
            file's column order (``t``, ``x``, ``y``, ``theta``, ..., ``e1``, ``e2``, ``e3``, ...;
            with ``estimation`` also ``v_hat`` .. ``theta_meas`` and ``e1_hat`` .. ``e5_hat``);
            None with ``simulate(..., trajectory=False)``.
        config: the resolved config (config.resolved.yaml) as a dict; ``simulate(run.config)``
            runs it again.
        config_yaml: the same as YAML text.
    """

    __slots__ = ("status", "message", "metrics", "metrics_perceived", "summary", "trajectory", "config",
                 "config_yaml")

    def __init__(self, raw):
        self.status = raw["status"]
        self.message = raw["message"]
        self.summary = raw["summary"]
        self.metrics = self.summary["metrics"]
        self.metrics_perceived = self.summary.get("metrics_perceived")
        self.trajectory = raw["trajectory"]
        self.config = raw["config"]
        self.config_yaml = raw["config_yaml"]

    @property
    def ok(self) -> bool:
        """True when the run reached the end (status "ok")."""
        return self.status == "ok"

    def __repr__(self):
        if self.trajectory is None:
            rows = "trajectory=None"
        else:
            rows = f"samples={len(next(iter(self.trajectory.values()))) if self.trajectory else 0}"
        return (f"<biotrack.Run status={self.status!r} {rows} "
                f"end_time={self.summary.get('end_time')!r}>")


def simulate(config, overrides=None, *, seed=None, base_dir=None, sample=None,
             trajectory=True) -> Run:
    """Run one closed-loop simulation, as ``biotrack simulate CONFIG``.

    Args:
        config: a config file's path, or a dict in the config schema (as ``yaml.safe_load``
            of a config file gives).
        overrides: dict of dotted keys to values, the command's ``--set``, applied after the
            config is read, e.g. ``{"robot.torque_limit": float("inf")}``.
        seed: the command's ``--seed`` (overrides the config's ``seed``).
        base_dir: folder that relative paths in a dict config resolve against (default: the
            current folder); a file config's paths resolve against its own folder.
        sample: replay sample k of the config's campaign block (``--sample k``).
        trajectory: False keeps the metrics only (``run.trajectory`` is None): the same
            metrics, bit for bit, a faster run and a Run that pickles in a few kB (to send
            back from a process pool or a dask task).

    Returns:
        a ``Run``; ``run.trajectory[c]`` equals column c of the command's trajectory.csv
        exactly (the file holds shortest round-trip decimals).

    Raises:
        InputError: the config is missing, unreadable or invalid (the message names the file,
            key and line, and suggests the key meant for a misspelt one).
        SolverError: a numerical library failed outright.
    """
    return Run(_core.simulate(config, overrides, _seed(seed), _base_dir(base_dir),
                              _count(sample, "sample"), bool(trajectory)))


def _not_real(v):
    """A bool or a complex value: numbers to float(), but not gains (True would run as 1.0, and
    5+3j as 5 with its imaginary part dropped)."""
    return isinstance(v, (bool, complex, _np.bool_, _np.complexfloating))


def _params_items(keys, params):
    """[(key, float), ...] for the library, or the command's --params text as it is."""
    if params is None:
        return []
    if isinstance(params, str):  # the command's --params text, read as the command reads it
        return params
    if hasattr(params, "keys"):
        items = list(params.items())
    else:
        try:
            array = _np.asarray(params)
            # numpy promotes [np.bool_(True), 2.0] to floats: look at the given items too.
            given = list(params) if isinstance(params, (list, tuple)) else []
            if (array.dtype.kind in "bcO" and any(_not_real(v) for v in array.ravel().tolist())
                    or any(_not_real(v) for v in given)):
                raise TypeError
            values = array.astype(float).ravel()
        except (TypeError, ValueError):
            raise InputError(f"params: expected a dict {{key: value}} or {len(keys)} real numbers "
                             f"in the order {keys}, found {params!r}") from None
        if values.size != len(keys):
            raise InputError(f"params: expected {len(keys)} values in the order {keys} "
                             f"(or a dict), found {values.size}")
        items = list(zip(keys, values.tolist()))
    out = []
    for k, v in items:
        try:
            if _not_real(v):
                raise TypeError
            x = float(v)
        except (TypeError, ValueError):
            raise InputError(f"params[{k!r}]: expected a finite number > 0, found {v!r}") from None
        if not _math.isfinite(x):
            raise InputError(f"params[{k!r}]: expected a finite number > 0, found {x!r}")
        out.append((str(k), x))
    return out


class Problem:
    """A tuning problem loaded once, for many evaluations (an outside optimizer's loop).

    ``Problem(path, overrides=None, seed=None, threads=0)`` loads it as ``biotrack evaluate``
    does: ``overrides`` (the ``--set``) and ``seed`` (``--seed``) apply to every scenario.
    ``threads`` runs scenarios in parallel (0: one per core, at most one per scenario).

    Attributes:
        parameters: the dotted keys of the searched gains, in the problem's order.
        lower, upper, base: numpy arrays of their bounds and their values in the base config.
        continuous: whether gradients are available (every scenario runs the continuous loop).
    """

    def __init__(self, path, overrides=None, *, seed=None, threads=0):
        # What it was made from: a pickle (a dask task, a multiprocessing pool) carries these
        # few values and loads the problem again where it is unpickled, not the loaded problem.
        # The path absolute: a worker may run in another folder.
        self._args = (_os.path.abspath(_os.fspath(path)), overrides)
        self._kwargs = {"seed": seed, "threads": int(threads)}
        self._p = _core.Problem(_os.fspath(path), overrides, _seed(seed), int(threads))
        self.file = self._p.file
        self.parameters = list(self._p.parameters)
        self.lower = _np.array(self._p.lower, dtype=float)
        self.upper = _np.array(self._p.upper, dtype=float)
        self.base = _np.array(self._p.base, dtype=float)
        self.continuous = bool(self._p.continuous)

    @property
    def bounds(self):
        """[(lower, upper), ...] in parameter order, as scipy.optimize.minimize takes them."""
        return list(zip(self.lower.tolist(), self.upper.tolist()))

    def vector(self, by_key) -> _np.ndarray:
        """A {key: value} dict (a gradient, the parameters) as an array in parameter order."""
        return _np.array([by_key[k] for k in self.parameters], dtype=float)

    def evaluate(self, params=None, gradient=False, *, smooth=False) -> dict:
        """One evaluation; see ``biotrack.evaluate``."""
        return self._p.evaluate(_params_items(self.parameters, params), bool(gradient),
                                bool(smooth))

    def __reduce__(self):
        return (_problem_from_args, (self._args, self._kwargs))

    def __repr__(self):
        return f"<biotrack.Problem {self.file!r} parameters={self.parameters}>"


def _problem_from_args(args, kwargs):
    return Problem(*args, **kwargs)


def evaluate(problem, params=None, gradient=False, *, smooth=False, overrides=None, seed=None,
             threads=0) -> dict:
    """Score one parameter set of a tuning problem, as ``biotrack evaluate PROBLEM``.

    Args:
        problem: the problem file's path (its ``base`` and scenario configs resolve against its
            folder, as for the command) or a ``Problem``.
        params: {dotted.key: value} (unnamed parameters keep the base config's values), a
            sequence / numpy array of every parameter in ``Problem.parameters``' order, or the
            command's ``--params`` JSON text.
        gradient: add dJ/dparameter from CVODES forward sensitivities (continuous mode).
        smooth: add ``smooth_constraints``, the smooth values the tuner holds in place of the
            exact ones (smooth maxima bound the exact maxima from above); ``constraint_gradients``
            are their gradients, so an optimizer that takes a constraint's value and gradient
            should take this value.
        overrides, seed, threads: as for ``Problem`` (only with a path).

    Returns:
        the command's JSON object: ``cost``, ``constraints`` (exact values), ``feasible``,
        ``limits``, ``scenarios`` and with ``gradient`` ``gradient`` ({key: dJ/dkey}); plus,
        with ``gradient``, ``constraint_gradients`` ({constraint: {key: d value / d key}}), so
        scipy's SLSQP or trust-constr can hold the constraints.
    """
    if not isinstance(problem, Problem):
        problem = Problem(problem, overrides, seed=seed, threads=threads)
    elif overrides is not None or seed is not None:
        raise InputError("overrides and seed apply when the problem is loaded: pass them to "
                         "Problem(...)")
    return problem.evaluate(params, gradient, smooth=smooth)


# Per worker process of a dask cluster: the problems tune(client=) tasks have loaded, idle ones
# by what they were loaded from (a task of the next evaluation takes one here; tasks running at
# once on a worker's threads each take their own, as one makes one range at a time).
_TUNE_RUNS = {}
_TUNE_RUNS_LOCK = _threading.Lock()


def _tune_runs(path, overrides, threads, problem_hash, fresh_seeds, x, gradient, first, last):
    """Runs [first, last) of one evaluation of a tune(client=) search, as run records: what a dask
    worker runs (a module-level function, so it pickles by name)."""
    key = (path, repr(overrides), int(fresh_seeds), int(threads), problem_hash)
    with _TUNE_RUNS_LOCK:
        idle = _TUNE_RUNS.get(key)
        runs = idle.pop() if idle else None
    if runs is None:
        runs = _core.TuneRuns(path, overrides, int(fresh_seeds), int(threads))
        if runs.hash != problem_hash:
            raise InputError("%s: the worker on %s reads another problem (problem hash %s, the "
                             "client's is %s): every worker must see the same problem file and "
                             "scenario configs" % (path, _socket.gethostname(), runs.hash,
                                                   problem_hash))
    try:
        return runs.runs(x, gradient, first, last)
    finally:
        with _TUNE_RUNS_LOCK:
            if key not in _TUNE_RUNS and len(_TUNE_RUNS) >= 4:
                _TUNE_RUNS.clear()  # problems of searches that have ended
            _TUNE_RUNS.setdefault(key, []).append(runs)


def tune(problem, *, overrides=None, seed=None, threads=0, out=None, resume=False,
         progress=None, client=None, tasks=None) -> dict:
    """Search the controller gains of a tuning problem, as ``biotrack tune PROBLEM``.

    Args:
        problem: the problem file's path.
        overrides: the ``--set`` (every scenario); seed: the optimizer's seed (``--seed``).
        threads: scenarios in parallel (0: one per core); with ``client``, per task (0: one).
        out: when given, write tuned.yaml, tuning.json, history.csv, scenarios/ and
            checkpoint.json there, as the command does.
        resume: continue from ``out``'s checkpoint.json.
        progress: called now and then with a dict {evaluations, max_evaluations, best_cost,
            feasible, violation, elapsed, remaining, phase} (the command's progress lines); an
            exception it raises stops the search and propagates.
        client: a ``dask.distributed.Client``: each evaluation's runs (scenarios x samples x
            noise seeds, with their sensitivities for a gradient) are made on the cluster, in
            ``tasks`` tasks, each worker loading the problem from its absolute path (a shared
            folder: every worker must read the same problem and scenario files; a worker that
            reads other ones is refused by the problem's hash). The search, its checkpoint and
            the final phase's verify run here. The result is the one the local search reaches with
            the same seed, bit for bit, where the budget is the evaluation count (a max_time cut
            depends on the speed, here as on one machine); a task lost with its worker is run
            again by the scheduler; with ``out``, a stopped search continues with
            ``resume=True``.
        tasks: tasks per evaluation with ``client`` (default: two per worker thread of the
            cluster when the search starts, divided by ``threads``; at most one per run).

    Returns:
        tuning.json's object (initial_cost, final_cost, feasible, parameters, constraints, ...),
        plus ``tuned_config_yaml``, the text of tuned.yaml.
    """
    path = _os.fspath(problem)
    threads = int(threads)
    dispatch = None
    if client is not None:
        # As every worker resolves it, whatever its working folder (the files written here keep
        # the path as given).
        worker_path = _os.path.abspath(path)
        per_task = threads if threads > 0 else 1  # a negative count is refused below
        if tasks is None:
            tasks = max(1, 2 * sum(client.nthreads().values()) // per_task)
        count = _count(tasks, "tasks")
        if not count:
            raise InputError("tasks: must be >= 1, found %r" % (tasks,))

        def dispatch(problem_hash, fresh_seeds, x, gradient, num_runs):
            k = max(1, min(count, num_runs))
            edges = [num_runs * i // k for i in range(k + 1)]
            futures = [client.submit(_tune_runs, worker_path, overrides, per_task, problem_hash,
                                     fresh_seeds, x, gradient, a, b, pure=False)
                       for a, b in zip(edges, edges[1:])]
            return client.gather(futures)  # the first failed task's exception propagates
    elif tasks is not None:
        raise InputError("tasks: the tasks per evaluation on a cluster; needs client=")
    return _core.tune(path, overrides, _seed(seed), threads, "" if out is None else _os.fspath(out),
                      bool(resume), progress, dispatch)


def verify(config, disturbance_bound, *, tracking_tolerance=None, overrides=None, seed=None,
           base_dir=None) -> dict:
    """Stability conditions, margins, ultimate bound and Lyapunov checks, as ``biotrack verify``.

    Args:
        config: a path or a config dict (see ``simulate``).
        disturbance_bound: (dv, dw), the bound on the constant disturbance in m/s^2 and
            rad/s^2 (``--disturbance-bound dv,dw``).
        tracking_tolerance: position tolerance [m]; the tracking margin then enters the
            verdict.
        overrides, seed, base_dir: as for ``simulate``.

    Returns:
        verify.json's object; ``result["verdict"]`` is "pass" or "fail" (the command exits 2
        on "fail").
    """
    try:
        dv, dw = (float(x) for x in disturbance_bound)
    except (TypeError, ValueError):
        raise InputError("disturbance_bound: expected two numbers (dv, dw), found "
                         f"{disturbance_bound!r}") from None
    for name, x in (("dv", dv), ("dw", dw)):
        if not _math.isfinite(x) or x < 0:
            raise InputError(f"disturbance_bound: expected two finite numbers >= 0 as (dv, dw); "
                             f"found {x!r} for {name}")
    return _core.verify(config, dv, dw, tracking_tolerance, overrides, _seed(seed),
                        _base_dir(base_dir))


def fit_noise(log, model, *, config=None, overrides=None, method="mle", full=False,
              false_switch_rate=0.01, base_dir=None) -> dict:
    """Fit the noise covariances W, N of a log, as ``biotrack fit-noise LOG --model MODEL``.

    Args:
        log: the log CSV (velocity: t,tau_l,tau_r,v_meas,omega_meas; pose:
            t,v,omega,x_meas,y_meas,theta_meas), e.g. a noisy run's velocity_log.csv.
        model: "velocity" (KF) or "pose" (EKF).
        config: a path or config dict of the robot the log was recorded on: its plant
            (``plant:``, else ``robot:``) gives the velocity model's input matrix, friction and
            bias. Default: the config.resolved.yaml beside the log (a ``simulate`` run
            directory has one), as the command; the velocity model requires one of the two.
        method: "mle" (maximum likelihood) or "als" (autocovariance least squares).
        full: fit full covariance matrices (default diagonal).
        false_switch_rate: target fraction of falsely switched samples for the ASIF/AESIF
            threshold.

    Returns:
        noise.yaml's mapping (covariances, standard errors, switch threshold, ...).

    Raises:
        InputError: a bad log or options, no robot for the velocity model, or a log that does
            not determine a variance (no finite standard error, or one above ten times the
            value: typically a velocity model without the robot's friction; the command exits
            1 and writes nothing).
        SolverError: the fit did not converge (the command exits 3).
    """
    return _core.fit_noise(_os.fspath(log), str(model), config, overrides, str(method),
                           bool(full), float(false_switch_rate), _base_dir(base_dir))


def fit_model(log, config, *, overrides=None, input_delay=None, out=None, base_dir=None) -> dict:
    """Identify the robot from a velocity log, as ``biotrack fit-model LOG --config CONFIG``.

    Args:
        log: the velocity log CSV (t,tau_l,tau_r,v_meas,omega_meas; uniform t, row k's torques
            held over [t_(k-1), t_k]), e.g. a sampled run's velocity_log.csv.
        config: a path or config dict of the robot: its plant's half track and wheel radius are
            known; its mass, inertia, friction, bias and noise.velocity are where the search
            starts.
        overrides: the command's ``--set`` on the config, a dict of dotted keys.
        input_delay: pin the input delay in whole samples (0..48); None finds it from the data.
        out: a folder to write model.yaml and model_fit.csv into, as the command's ``--out``.
        base_dir: folder that relative paths in a dict config resolve against.

    Returns:
        model.yaml's mapping (robot, noise, fit with standard errors and the input delay's
        likelihoods, campaign, whiteness test).

    Raises:
        InputError: a bad log, config or option, or a log that identifies neither channel.
        SolverError: the fit did not converge (the command exits 3).
    """
    most = _core.MAX_INPUT_DELAY
    if input_delay is None:
        delay = -1  # found from the data
    elif (isinstance(input_delay, bool) or not hasattr(input_delay, "__index__")
          or not 0 <= input_delay.__index__() <= most):
        raise InputError(f"input_delay: expected a whole number of samples in 0..{most} or None "
                         f"(found from the data), found {input_delay!r}")
    else:
        delay = input_delay.__index__()
    return _core.fit_model(_os.fspath(log), config, overrides, delay,
                           "" if out is None else _os.fspath(out), _base_dir(base_dir))


def export(config, format, *, node="biotrack_controller", namespace="", overrides=None, out=None,
           base_dir=None) -> str:
    """The deployment file of a config, as ``biotrack export CONFIG --format FORMAT``.

    Args:
        config: a path or config dict (a tuned.yaml: its provenance is carried into the file).
        format: "ros2" (ROS 2 parameters YAML), "json" or "header" (a C++17 header).
        node: the ROS node name; the header's namespace.
        namespace: a ROS namespace level above the node.
        overrides: the command's ``--set`` on the config, a dict of dotted keys.
        out: the file to write (as the command's ``--out``); None writes nothing.
        base_dir: folder that relative paths in a dict config resolve against.

    Returns:
        the file's text, byte for byte what the command writes. A config on which the runtime's
        create would refuse every step is refused (InputError) and nothing is written.
    """
    return _core.export(config, str(format), str(node), str(namespace), overrides,
                        "" if out is None else _os.fspath(out), _base_dir(base_dir))


class Filter:
    """The config's velocity or pose filter, as ``biotrack filter`` and the sampled loop run it.

    ``Filter(config, kind, overrides=None, base_dir=None)``: ``config`` a path or config dict
    whose ``estimation`` block has the filter (``kind`` "velocity": KF/SIF/ASIF on (v, omega);
    "pose": EKF/UKF/ESIF/AESIF on (x, y, theta)), with its robot (the velocity model), initial
    state, ``simulation.sample_time`` (the period of every step) and model faults.

    Conventions (where FilterPy differs): every step predicts, then updates, including the
    first: the first measurement's prior is P0 + W with P0 = initial_cov_scale W, from the
    config's initial state. A velocity step's input is the torque (tau_l, tau_r) held over the
    period before the measurement (velocity_log.csv pairs them so; in trajectory.csv that torque
    is on the row before); a pose step's input is the (v, omega) used to predict into the
    measurement's time (pose_log.csv: the velocity estimate of the row before). The estimate
    after a step is ``state``; the deployment JSON file flattens full covariances row-major.

    Attributes:
        state: the estimate after the last step (numpy array of 2 or 3).
        covariance: its covariance P (2 x 2 or 3 x 3).
        switched: whether the last update used the ASIF/AESIF's switched gain.
        period, kind, type: the step [s], "velocity"/"pose", the filter's type ("kf", ...).
    """

    def __init__(self, config, kind, overrides=None, *, base_dir=None):
        if hasattr(config, "__fspath__"):
            config = _os.fspath(config)
        self._f = _core.Filter(config, str(kind), overrides, _base_dir(base_dir))

    def step(self, u, z=None, u_cov=None) -> _np.ndarray:
        """One period: predict with input ``u`` (2 numbers), update with ``z`` (2 or 3 numbers;
        None or all NaN: no reading, predict only). Returns the estimate. ``u_cov`` (2 x 2): the
        covariance of a pose filter's input (v, omega), which it propagates when its
        ``input_uncertainty`` is ``velocity_filter`` (the default; then required, as ``run``
        requires ``input_cov``); other filters ignore it.

        Raises:
            InputError: a non-finite input, or ``z`` partly NaN, infinite or of the wrong size.
        """
        return self._f.step(u, z, u_cov)

    def run(self, t, inputs, measurements, input_cov=None) -> dict:
        """The filter from its initial state over arrays, as ``biotrack filter`` over a log:
        ``t`` (n, uniform at the config's sample time), ``inputs`` (n x 2), ``measurements``
        (n x 2 or n x 3; a row of NaN: no reading), and for a pose filter whose
        ``input_uncertainty`` is ``velocity_filter`` ``input_cov`` (n x 3: var_v, var_omega,
        cov_v_omega of each row's input, pose_log.csv's columns). Does not change this object's
        state.

        Returns:
            {"t", "estimates" (n x d), "variances" (n x d: P's diagonal), "switched" (n bools),
            "dropouts" (rows without a reading)}.
        """
        return self._f.run(t, inputs, measurements, input_cov)

    def reset(self) -> None:
        """Back to the initial state and P0."""
        self._f.reset()

    @property
    def state(self) -> _np.ndarray:
        return self._f.state

    @property
    def covariance(self) -> _np.ndarray:
        return self._f.covariance

    @property
    def switched(self) -> bool:
        return self._f.switched

    @property
    def period(self) -> float:
        return self._f.period

    @property
    def kind(self) -> str:
        return self._f.kind

    @property
    def type(self) -> str:
        return self._f.type

    def __repr__(self):
        return f"<biotrack.Filter {self.kind} {self.type} period={self.period}>"


class Controller:
    """The runtime controller that ships (``libbiotrack_runtime.so``'s class), stepped from
    Python: the same code, the same numbers as the C ABI and the sampled loop of ``simulate``.

    ``Controller(config, overrides=None, base_dir=None)`` builds it from a config (a path or a
    config dict): its model of the robot (``robot:``), laws, gains, control period, reference and,
    with an ``estimation`` block, its two filters. ``Controller.from_export(path)`` builds it from
    a deployment file ``biotrack export`` wrote (ROS 2 YAML, JSON or C++ header), exactly as the
    runtime library loads it.

    ``step(t, z)`` takes the measurement ``z = [x, y, theta, v, omega]`` at time ``t`` [s] and
    returns the wheel torques ``[tau_l, tau_r]`` [N m] (numpy array). The pose's three or the
    velocity's two numbers all NaN mean no reading (a dropout: the filters predict). A call the
    controller refuses (a non-finite or partly missing measurement, time not advancing, a call
    less than half a period after the last, a jump of more than 1000 periods, no reference)
    raises ``StepRefused`` (an ``InputError``) whose ``status`` and ``status_name`` are the C
    ABI's; the controller's state is then as it was before the call.

    Attributes:
        estimate: what the controller acted on at the last accepted call (its filters'
            estimates, or the measurement without filters): [x, y, theta, v, omega].
        torque: the torques of the last accepted call.
        period: the control period [s]; has_reference: whether ``step`` has a reference to
            follow (``step_desired`` needs none).
    """

    def __init__(self, config, overrides=None, *, base_dir=None):
        if hasattr(config, "__fspath__"):
            config = _os.fspath(config)
        self._c = _core.Controller.from_config(config, overrides, _base_dir(base_dir))

    @classmethod
    def from_export(cls, path) -> "Controller":
        """The controller of a deployment file (``biotrack export``'s ROS 2, JSON or header)."""
        self = cls.__new__(cls)
        self._c = _core.Controller.from_export(_os.fspath(path))
        return self

    def step(self, t, z) -> _np.ndarray:
        """One control period at time ``t`` with the measurement ``z`` (5 numbers): follows the
        carried reference. Returns [tau_l, tau_r].

        Raises:
            StepRefused: the controller refused the call (its ``status`` says why).
        """
        return self._c.step(float(t), z)

    def step_desired(self, t, z, desired) -> _np.ndarray:
        """As ``step``, following ``desired`` = [x_d, y_d, theta_d, v_d, omega_d, v_d', omega_d']
        (a planner's motion) instead of the reference."""
        return self._c.step_desired(float(t), z, desired)

    def reset(self) -> None:
        """Back to the state after construction (neurons, filters, time)."""
        self._c.reset()

    @property
    def estimate(self) -> _np.ndarray:
        return self._c.estimate

    @property
    def torque(self) -> _np.ndarray:
        return self._c.torque

    @property
    def period(self) -> float:
        return self._c.period

    @property
    def has_reference(self) -> bool:
        return self._c.has_reference

    def __repr__(self):
        return f"<biotrack.Controller period={self.period}>"


def _parse_table(text):
    lines = text.splitlines()
    if not lines:
        return {}
    header = lines[0].split(",")
    cells = [line.split(",") for line in lines[1:] if line]
    table = {}
    for j, name in enumerate(header):
        column = [row[j] for row in cells]
        if name in ("sample", "seed"):
            table[name] = _np.array([int(v) for v in column], dtype=_np.uint64)
            continue
        try:
            table[name] = _np.array([float(v) for v in column], dtype=float)
        except ValueError:
            table[name] = column
    return table


def _shard_of(shard):
    try:
        index, count = shard
    except (TypeError, ValueError):
        raise InputError("shard: expected (index, count), found %r" % (shard,)) from None
    if index is None or count is None:
        raise InputError("shard: expected (index, count), found %r" % (shard,))
    return _count(index, "shard index"), _count(count, "shard count")


def _campaign_shard(config, samples, index, count, threads, overrides, seed, folder, base_dir):
    """One shard into ``folder``: what a dask worker runs (a module-level function, so it pickles
    by name)."""
    return _core.campaign(config, samples, threads, overrides, seed, folder, base_dir, None, index,
                          count)


def campaign(config, samples=None, *, threads=1, overrides=None, seed=None, out=None,
             base_dir=None, progress=None, shard=None, client=None, shards=None) -> dict:
    """Monte Carlo runs over a config's ``campaign:`` block, as ``biotrack campaign`` followed by
    ``biotrack merge``.

    Args:
        config: a path or a config dict with a ``campaign: {vary: ...}`` block.
        samples: the number of samples N (default: the block's ``samples``).
        threads: worker threads, one simulator each (per shard with ``client``).
        overrides, seed, base_dir: as for ``simulate``.
        out: folder to keep the part files (part-<i>-of-<n>.csv/.json), campaign.csv and
            summary.json in (default: a temporary folder, removed afterwards; required with
            ``shard`` and ``client``). The part files are written as samples finish: a campaign
            stopped (Ctrl-C, an exception of ``progress``, a killed worker) keeps the samples it
            finished there, and the same call again runs only the rest, as a re-run of
            ``biotrack campaign --out`` does.
        progress: called after each sample with {done, total, failed, sample, status}; an
            exception it raises stops the campaign (the samples in flight finish) and
            propagates. Not with ``client``.
        shard: ``(index, count)``: run only the samples k with k mod count = index, as
            ``--shard-index``/``--shard-count``; returns the shard's {shard, samples, failures,
            part_table, part_manifest} unless it holds every sample. Merge the parts with
            ``merge``.
        client: a ``dask.distributed.Client``: the campaign runs as ``shards`` shards (default
            two per worker), one task each, every shard writing its part files into ``out``,
            which every worker must see (a shared folder); a task lost with its worker is re-run
            by the scheduler and resumes from its part files (which it writes every 16 rows: the
            rows a killed worker had not written yet are run again). The parts are then merged into
            ``out`` (campaign.csv byte-identical to a one-process run's).
        shards: the number of shards with ``client``.

    Returns:
        summary.json's object (per metric count, mean, p05, p50, p95, min, max, worst; failures;
        the worst samples with their replay commands), plus ``table``: campaign.csv as a dict
        column -> numpy array (``status`` a list of strings).
    """
    n = _count(samples, "samples")
    if client is not None:
        if shard is not None or progress is not None:
            raise InputError("client: runs the whole campaign; give no shard and no progress")
        if out is None:
            raise InputError("out: expected a folder every worker sees, for the part files")
        folder = _os.path.abspath(_os.fspath(out))
        _os.makedirs(folder, exist_ok=True)
        if shards is None:
            shards = 2 * max(1, len(client.scheduler_info().get("workers", {})))
        count = _count(shards, "shards")
        if not count:
            raise InputError("shards: must be >= 1, found %r" % (shards,))
        if isinstance(config, (str, _os.PathLike)):
            config = _os.path.abspath(_os.fspath(config))
        # Paths as every worker resolves them, whatever its working folder.
        base = _os.path.abspath(_base_dir(base_dir) or _os.curdir)
        futures = [client.submit(_campaign_shard, config, n, i, count, int(threads), overrides,
                                 _seed(seed), folder, base, pure=False)
                   for i in range(count)]
        client.gather(futures)  # the first failed shard's exception propagates
        return merge([folder], out=folder)
    if shards is not None:
        raise InputError("shards: the number of tasks on a cluster; needs client=")
    if shard is not None:
        index, count = _shard_of(shard)
        if out is None:
            raise InputError("out: expected a folder for the shard's part files")
    else:
        index, count = 0, 1

    def run(folder):
        return _core.campaign(config, n, int(threads), overrides, _seed(seed), folder,
                              _base_dir(base_dir), progress, index, count)

    if out is None:
        with _tempfile.TemporaryDirectory(prefix="biotrack-campaign-") as folder:
            result = run(folder)
    else:
        folder = _os.fspath(out)
        _os.makedirs(folder, exist_ok=True)
        result = run(folder)
    if "campaign_csv" in result:
        result["table"] = _parse_table(result.pop("campaign_csv"))
    return result


def merge(inputs, *, out) -> dict:
    """``biotrack merge INPUTS --out OUT``: the part tables under ``inputs`` (folders or part
    files; a path or a list of them) merged into ``out``/campaign.csv and summary.json. Refuses,
    naming each, parts that are missing or incomplete, and parts of another campaign.

    Returns:
        summary.json's object plus ``table`` (campaign.csv as columns) and ``parts``.
    """
    if isinstance(inputs, (str, _os.PathLike)):
        inputs = [inputs]
    if out is None:
        raise InputError("out: expected a folder for campaign.csv and summary.json")
    result = _core.merge([_os.fspath(p) for p in inputs], _os.fspath(out))
    result["table"] = _parse_table(result.pop("campaign_csv"))
    return result
