"""The Python module against the command it wraps: the same inputs must give the same outputs,
since both run the same library calls. The command's files hold shortest round-trip decimals,
so parsed back they are the very doubles the module returns; where a tolerance appears below it
is the one the command's output format allows."""

import csv
import math
import os
import pathlib
import shutil
import threading

import numpy as np
import pytest
import yaml

import biotrack
from conftest import read_json, run_command, source

CIRCLE = source("configs/paper/circle_bb_bsmc.yaml")
NOISY_LINE = source("configs/paper/noisy_line_bb_bsmc.yaml")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[j]) for r in body]) for j, name in enumerate(header)}


# ---- simulate ------------------------------------------------------------------------------


@pytest.mark.parametrize("config", [CIRCLE, NOISY_LINE])
def test_simulate_on_a_dict_equals_the_commands_trajectory_csv(tmp_path, config):
    run_command("simulate", config, "--set", "simulation.duration=4", "--out", tmp_path, "-q")
    expected = read_csv(tmp_path / "trajectory.csv")
    with open(config) as f:
        tree = yaml.safe_load(f)
    run = biotrack.simulate(tree, {"simulation.duration": 4}, base_dir=pathlib.Path(config).parent)
    assert run.status == "ok"
    assert list(run.trajectory) == list(expected)  # the same columns in the same order
    for name, column in expected.items():
        got = run.trajectory[name]
        assert got.dtype == np.float64 and got.shape == column.shape, name
        # Exact: the same doubles (the csv round-trips them); the check allows 1e-14.
        np.testing.assert_allclose(got, column, rtol=0, atol=1e-14, err_msg=name)
    summary = read_json(tmp_path / "summary.json")
    assert run.metrics == summary["metrics"]
    # With estimation (the noisy line) the perceived errors' metrics too; None without.
    assert run.metrics_perceived == summary.get("metrics_perceived")
    assert (run.metrics_perceived is None) == (config == CIRCLE)
    assert run.summary["status"] == summary["status"]


def test_simulate_on_a_path_with_overrides_and_seed_equals_the_command(tmp_path):
    sets = {"simulation.duration": 3.0, "controller.dynamic.k4": 2.5}
    run_command("simulate", NOISY_LINE, "--set", "simulation.duration=3", "--set",
                "controller.dynamic.k4=2.5", "--seed", 7, "--out", tmp_path, "-q")
    expected = read_csv(tmp_path / "trajectory.csv")
    run = biotrack.simulate(NOISY_LINE, sets, seed=7)
    for name, column in expected.items():
        np.testing.assert_array_equal(run.trajectory[name], column, err_msg=name)
    assert run.config["controller"]["dynamic"]["k4"] == 2.5
    assert run.config["seed"] == 7
    # The resolved config runs the same loop again (config.resolved.yaml reproduces a run).
    again = biotrack.simulate(run.config)
    np.testing.assert_array_equal(again.trajectory["e1"], run.trajectory["e1"])


def test_a_seed_beyond_int64_comes_back_as_the_same_integer():
    # Half of all 64-bit seeds (a campaign's sample seeds among them) exceed 2^63 - 1: the
    # returned config holds the exact integer, so it can be fed back and runs the same loop.
    big = 15847914186252977247
    run = biotrack.simulate(NOISY_LINE, {"simulation.duration": 1.0}, seed=big)
    assert run.config["seed"] == big and isinstance(run.config["seed"], int)
    again = biotrack.simulate(run.config)
    np.testing.assert_array_equal(again.trajectory["e1"], run.trajectory["e1"])


def test_a_diverging_run_is_a_status_not_an_exception():
    run = biotrack.simulate(CIRCLE, {"simulation.duration": 5.0, "simulation.divergence_threshold": 1.0})
    assert run.status == "diverged" and not run.ok
    assert run.message


# ---- errors --------------------------------------------------------------------------------


def test_a_misspelt_key_raises_input_error_naming_it():
    with open(CIRCLE) as f:
        tree = yaml.safe_load(f)
    tree["robot"]["mas"] = tree["robot"].pop("mass")
    with pytest.raises(biotrack.InputError) as e:
        biotrack.simulate(tree)
    assert isinstance(e.value, ValueError)
    assert "robot.mas" in str(e.value) and "mass" in str(e.value)


def test_input_errors_carry_the_commands_message(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(pathlib.Path(CIRCLE).read_text().replace("k4: 1.0", "k4: -1.0"))
    r = run_command("simulate", bad, "--out", tmp_path / "out", check=False)
    assert r.returncode == 1
    with pytest.raises(biotrack.InputError) as e:
        biotrack.simulate(bad)
    # The command prints "error: " + the message; the exception is the message itself, with
    # the file, the key and the line.
    assert r.stderr.strip() == "error: " + str(e.value)
    assert f"{bad}:" in str(e.value) and "k4" in str(e.value)
    with pytest.raises(biotrack.InputError, match="overrides\\['robot.mass'\\]"):
        biotrack.simulate(CIRCLE, {"robot.mass": "heavy"})
    with pytest.raises(biotrack.InputError, match="nonexistent"):
        biotrack.simulate(tmp_path / "nonexistent.yaml")
    with pytest.raises(biotrack.InputError, match="expected a path or a dict"):
        biotrack.simulate(42)
    with pytest.raises(biotrack.InputError, match="expected a number, string"):
        biotrack.simulate({"robot": {"mass": object()}})
    with pytest.raises(biotrack.InputError, match="threads: must be in 0..256"):
        biotrack.Problem(source("configs/tune/paper.yaml"), threads=-3)
    with pytest.raises(biotrack.InputError, match="disturbance_bound"):
        biotrack.verify(CIRCLE, disturbance_bound=(-1, 0.5))
    with pytest.raises(biotrack.InputError, match="model"):
        biotrack.fit_noise(tmp_path / "log.csv", model="speed")


def test_numpy_values_mean_what_python_values_mean():
    # A complex value is no number of a config (5+3j ran as 5); a numpy bool is a bool, refused
    # where a number is expected as Python's True is (it ran as 1.0); a 0-d array is its value.
    for mass in (5 + 3j, np.complex128(5 + 3j)):
        with pytest.raises(biotrack.InputError, match="complex value"):
            biotrack.simulate({"robot": {"mass": mass}})
    for mass in (True, np.bool_(True)):
        with pytest.raises(biotrack.InputError, match="robot.mass"):
            biotrack.simulate({"robot": {"mass": mass}, "simulation": {"duration": 0.1}})
    plain = biotrack.simulate({"robot": {"mass": 6.0}, "simulation": {"duration": 0.5}})
    zero_d = biotrack.simulate({"robot": {"mass": np.array(6.0)}, "simulation": {"duration": 0.5}})
    assert zero_d.metrics == plain.metrics


def test_error_classes():
    assert issubclass(biotrack.InputError, ValueError)
    assert issubclass(biotrack.SolverError, RuntimeError)
    assert biotrack.simulate.__doc__ and "trajectory.csv" in biotrack.simulate.__doc__


# ---- evaluate ------------------------------------------------------------------------------

PARAMS = {"controller.dynamic.k4": 1.3, "controller.kinematic.k1": 0.9}


def test_evaluate_equals_the_commands_json_with_its_gradient(command):
    problem = source("configs/tune/paper.yaml")
    import json
    r = command("evaluate", problem, "--params", json.dumps(PARAMS), "--gradient",
                "--set", "simulation.duration=3")
    expected = json.loads(r.stdout)
    got = biotrack.evaluate(problem, PARAMS, gradient=True,
                            overrides={"simulation.duration": 3})
    assert set(got) == set(expected) | {"constraint_gradients"}
    # The same evaluation (threads only change the order scenarios finish in, not the sums).
    assert got["cost"] == pytest.approx(expected["cost"], rel=1e-12)
    assert got["feasible"] == expected["feasible"]
    assert got["limits"] == expected["limits"]
    assert got["constraints"] == pytest.approx(expected["constraints"], rel=1e-12)
    assert set(got["gradient"]) == set(expected["gradient"])
    for k, g in expected["gradient"].items():
        assert got["gradient"][k] == pytest.approx(g, rel=1e-9, abs=1e-12), k
    assert [s["name"] for s in got["scenarios"]] == [s["name"] for s in expected["scenarios"]]
    assert set(got["constraint_gradients"]) == set(expected["constraints"])
    for name, grad in got["constraint_gradients"].items():
        assert set(grad) == set(expected["gradient"]), name
    # The problem object gives the same numbers, from a dict or an array in parameter order.
    p = biotrack.Problem(problem, {"simulation.duration": 3})
    x = p.base.copy()
    for k, v in PARAMS.items():
        x[p.parameters.index(k)] = v
    by_array = p.evaluate(x, gradient=True)
    assert by_array["cost"] == pytest.approx(expected["cost"], rel=1e-12)
    np.testing.assert_allclose(p.vector(by_array["gradient"]), p.vector(expected["gradient"]),
                               rtol=1e-9, atol=1e-12)
    by_text = p.evaluate(json.dumps(PARAMS), gradient=True)  # the same run as the command's
    assert by_text["cost"] == pytest.approx(expected["cost"], rel=1e-12)
    # The values reach the library as numbers, not JSON text: the library's own messages.
    with pytest.raises(biotrack.InputError,
                       match=r"^params: controller.dynamic.k44: not a parameter of "):
        p.evaluate({"controller.dynamic.k44": 1.0})
    with pytest.raises(biotrack.InputError, match=r"^params: controller.dynamic.k4: must be a "
                                                  r"finite number > 0, found -0.5$"):
        p.evaluate({"controller.dynamic.k4": -0.5})
    with pytest.raises(biotrack.InputError, match=r"^--params: controller.dynamic.k44: "):
        p.evaluate('{"controller.dynamic.k44": 1.0}')  # the command's text, the command's name
    with pytest.raises(biotrack.InputError, match="expected 13 values"):
        p.evaluate([1.0, 2.0])
    # Gains are real numbers: a complex or a bool vector, or such an entry, is refused.
    for bad in (np.asarray(x, dtype=complex), [True] * 13, [np.bool_(True)] + list(x)[1:]):
        with pytest.raises(biotrack.InputError, match="real numbers"):
            p.evaluate(bad)
    with pytest.raises(biotrack.InputError, match="controller.dynamic.k4"):
        p.evaluate({"controller.dynamic.k4": 1 + 2j})


MARGIN_PROBLEM = """base: {base}
scenarios:
  - name: circle
    set: {{simulation.duration: 3.0, disturbance: {{type: constant, value: [1.0, 0.0]}}}}
parameters:
  controller.dynamic.k4: [0.1, 5.0]
objective: {{ise: {{e1: 1.0}}}}
constraints:
  disturbance_bound: [2.0, 0.5]
optimizer: {{algorithm: auto, max_evaluations: 60, seed: 1}}
verification: {{skip: [tracking]}}  # a 3 s run: the margin, not the tracking, is tested
"""


def test_scipy_slsqp_on_evaluate_reaches_the_tuners_optimum(tmp_path):
    """One gain, k4, under the BSMC margin k4 min(B4, D4) > delta4 with B4 = D4 = 4 and
    delta4 = 2: the margin, held 1 % above the bound (verify's bisection resolution), bounds k4
    from below by 1.01 x 2/4 = 0.505, and the cost (ISE of e1 under a constant disturbance on a
    short circle) grows with k4, so the optimum is k4 = 0.505."""
    scipy_optimize = pytest.importorskip("scipy.optimize")
    path = tmp_path / "problem.yaml"
    path.write_text(MARGIN_PROBLEM.format(base=CIRCLE))
    p = biotrack.Problem(path)
    costs = [p.evaluate([k])["cost"] for k in (0.5, 1.0, 2.0)]
    assert costs[0] < costs[1] < costs[2]  # the premise: the cost grows with k4

    def fun(x):
        e = p.evaluate(x, gradient=True)
        return e["cost"], p.vector(e["gradient"])

    def margin(x):  # >= 0 where the smooth margin holds
        e = p.evaluate(x, gradient=True, smooth=True)
        return e["smooth_constraints"]["disturbance_margin4"] - e["limits"]["disturbance_margin4"]

    def margin_jac(x):
        e = p.evaluate(x, gradient=True)
        return p.vector(e["constraint_gradients"]["disturbance_margin4"])

    res = scipy_optimize.minimize(fun, x0=[2.0], jac=True, method="SLSQP", bounds=p.bounds,
                                  constraints=[{"type": "ineq", "fun": margin, "jac": margin_jac}],
                                  options={"ftol": 1e-12, "maxiter": 100})
    tuned = biotrack.tune(path, threads=1)
    k_tuned = tuned["parameters"]["controller.dynamic.k4"]["final"]
    # Both stop at the bound: SLSQP within its step tolerance, the tuner within ~1e-5 above it
    # (its 1e-6 slack and xtol_rel 1e-6 of the unit box).
    assert res.x[0] == pytest.approx(0.505, abs=1e-4)
    assert k_tuned == pytest.approx(0.505, abs=1e-4)
    assert res.x[0] == pytest.approx(k_tuned, abs=2e-4)
    assert tuned["feasible"]


# ---- verify, fit-noise, campaign: the commands' outputs --------------------------------------


def drop(d, keys):
    """A copy of a nested dict without the (wall-time) keys."""
    if isinstance(d, dict):
        return {k: drop(v, keys) for k, v in d.items() if k not in keys}
    if isinstance(d, list):
        return [drop(v, keys) for v in d]
    return d


@pytest.mark.parametrize("config, bound", [(CIRCLE, "0.5,0.5"),
                                           (source("configs/paper/circle_cb_smc.yaml"), "5,5")])
def test_verify_equals_verify_json(tmp_path, config, bound):
    args = ["--set", "simulation.duration=5"]
    r = run_command("verify", config, "--disturbance-bound", bound, *args, "--out", tmp_path,
                    "-q", check=False)
    assert r.returncode in (0, 2), r.stderr
    expected = read_json(tmp_path / "verify.json")
    got = biotrack.verify(config, disturbance_bound=tuple(map(float, bound.split(","))),
                          overrides={"simulation.duration": 5})
    assert got == expected
    assert (got["verdict"] == "pass") == (r.returncode == 0)


def test_fit_noise_equals_noise_yaml(tmp_path):
    run_command("simulate", NOISY_LINE, "--out", tmp_path / "run", "-q")
    log = tmp_path / "run" / "velocity_log.csv"
    run_command("fit-noise", log, "--model", "velocity", "--out", tmp_path / "fit", "-q")
    with open(tmp_path / "fit" / "noise.yaml") as f:
        expected = yaml.safe_load(f)
    got = biotrack.fit_noise(log, model="velocity")
    wall = {"seconds", "wall_seconds", "elapsed_seconds"}
    assert drop(got, wall) == drop(expected, wall)


def test_fit_noise_uses_the_config_beside_the_log_or_requires_one(tmp_path):
    # A friction robot's log beside its config.resolved.yaml: the same fit as the command, with
    # the plant's friction in the velocity model (the paper's robot would be refused: its model
    # misses the friction). Moved away from its config, the velocity fit needs config=.
    run_command("simulate", source("configs/model/friction_robot.yaml"), "--set",
                "simulation.duration=30", "--out", tmp_path / "run", "-q")
    log = tmp_path / "run" / "velocity_log.csv"
    run_command("fit-noise", log, "--model", "velocity", "--out", tmp_path / "fit", "-q")
    with open(tmp_path / "fit" / "noise.yaml") as f:
        expected = yaml.safe_load(f)
    wall = {"seconds", "wall_seconds", "elapsed_seconds"}
    assert drop(biotrack.fit_noise(log, model="velocity"), wall) == drop(expected, wall)
    alone = tmp_path / "alone.csv"
    shutil.copy(log, alone)
    with pytest.raises(biotrack.InputError, match="config="):
        biotrack.fit_noise(alone, model="velocity")
    with pytest.raises(biotrack.InputError, match="misses dynamics"):
        biotrack.fit_noise(alone, model="velocity",
                           config={"robot": {"mass": 28.0, "inertia": 1.2, "half_track": 0.3,
                                             "wheel_radius": 0.1}})


def test_fit_model_equals_model_yaml(tmp_path):
    # A friction robot's closed-loop log: the command's model.yaml and fit_model's mapping agree
    # entry for entry and out= writes the command's files (one workflow, RunModelFit).
    config = source("configs/model/friction_robot.yaml")
    run_command("simulate", config, "--set", "simulation.duration=30", "--out", tmp_path / "run",
                "-q")
    log = tmp_path / "run" / "velocity_log.csv"
    run_command("fit-model", log, "--config", config, "--out", tmp_path / "fit", "-q")
    with open(tmp_path / "fit" / "model.yaml") as f:
        expected = yaml.safe_load(f)
    got = biotrack.fit_model(log, config, out=tmp_path / "py")
    assert drop(got, {"seconds"}) == drop(expected, {"seconds"})
    assert got["fit"]["input_delay_found"] is True
    with open(tmp_path / "py" / "model.yaml") as f:
        assert drop(yaml.safe_load(f), {"seconds"}) == drop(expected, {"seconds"})
    assert ((tmp_path / "py" / "model_fit.csv").read_bytes()
            == (tmp_path / "fit" / "model_fit.csv").read_bytes())
    pinned = biotrack.fit_model(log, config, input_delay=1)
    assert pinned["fit"]["input_delay"] == 1 and pinned["fit"]["input_delay_found"] is False
    for bad in (-1, 49, 1.5, True):
        with pytest.raises(biotrack.InputError, match="input.delay"):
            biotrack.fit_model(log, config, input_delay=bad)


def test_export_writes_the_commands_file(tmp_path):
    # Each format's text is the command's file byte for byte (the provenance names the same
    # config path); a config on which the runtime's create refuses every step is refused and
    # nothing is written, as by the command.
    config = source("configs/paper/circle_bb_bsmc.yaml")
    for fmt, ext in (("ros2", "yaml"), ("json", "json"), ("header", "h")):
        cli = tmp_path / f"cli.{ext}"
        run_command("export", config, "--format", fmt, "--node", "tracker", "--out", cli, "-q")
        text = biotrack.export(config, fmt, node="tracker", out=tmp_path / f"py.{ext}")
        assert text == cli.read_text()
        assert (tmp_path / f"py.{ext}").read_text() == text
    with pytest.raises(biotrack.InputError, match="^format: expected ros2 | json | header"):
        biotrack.export(config, "xml")
    bad = tmp_path / "bad.h"
    with pytest.raises(biotrack.InputError, match="runtime would refuse, so nothing was written"):
        biotrack.export(config, "header", overrides={"controller.kinematic.k1": 1e308}, out=bad)
    assert not bad.exists()
    with pytest.raises(biotrack.InputError, match="is a folder"):
        biotrack.export(config, "json", out=tmp_path)


def test_a_run_without_its_trajectory_has_the_same_metrics_and_pickles_small():
    import pickle
    full = biotrack.simulate(CIRCLE, {"simulation.duration": 5})
    lean = biotrack.simulate(CIRCLE, {"simulation.duration": 5}, trajectory=False)
    assert lean.trajectory is None and lean.status == full.status
    wall = {"wall_seconds"}
    assert drop(lean.summary, wall) == drop(full.summary, wall)  # the same metrics, bit for bit
    assert len(pickle.dumps(lean)) < 20000 < len(pickle.dumps(full))
    assert pickle.loads(pickle.dumps(lean)).metrics == full.metrics


def test_problem_pickles_as_what_it_was_made_from():
    # A dask task or a process pool gets the problem's path, overrides, seed and threads, and
    # loads it again: the same parameters and the same evaluation.
    import pickle
    problem = source("configs/tune/paper.yaml")
    p = biotrack.Problem(problem, {"simulation.duration": 2}, seed=3)
    blob = pickle.dumps(p)
    assert len(blob) < 1000  # the arguments, not the loaded scenarios
    q = pickle.loads(blob)
    assert q.parameters == p.parameters and q.file == os.path.abspath(p.file)
    np.testing.assert_array_equal(q.base, p.base)
    assert q.evaluate(PARAMS)["cost"] == p.evaluate(PARAMS)["cost"]


def test_filter_steps_and_runs_as_the_command(tmp_path):
    # A run with sensor faults (a pose dropout among them): Filter.run over its logs' arrays and
    # Filter.step row by row both give the command's estimates.csv and the run's own estimates,
    # to the last bit (the same filter code on the same doubles).
    config = source("configs/estimation/sensor_faults.yaml")
    run_command("simulate", config, "--set", "simulation.duration=11", "--out", tmp_path / "run",
                "-q")
    run_command("filter", tmp_path / "run" / "pose_log.csv", "--out", tmp_path / "f", "-q")
    expected = np.genfromtxt(tmp_path / "f" / "estimates.csv", delimiter=",", names=True)
    log = np.genfromtxt(tmp_path / "run" / "pose_log.csv", delimiter=",", names=True)
    meas = np.column_stack([log["x_meas"], log["y_meas"], log["theta_meas"]])
    assert np.isnan(meas[:, 0]).sum() == 100  # the pose dropout, 9-10 s
    f = biotrack.Filter(config, "pose")
    assert (f.kind, f.type, f.period) == ("pose", "aesif", 0.01)
    cov = np.column_stack([log["var_v"], log["var_omega"], log["cov_v_omega"]])
    out = f.run(log["t"], np.column_stack([log["v"], log["omega"]]), meas, cov)
    assert out["dropouts"] == 100
    assert np.array_equal(out["estimates"][:, 0], expected["x_hat"])
    assert np.array_equal(out["variances"][:, 2], expected["var_theta"])
    assert np.array_equal(out["switched"], expected["switched"].astype(bool))
    for k in range(len(log)):
        z = None if np.isnan(meas[k, 0]) else meas[k]
        c = [[cov[k, 0], cov[k, 2]], [cov[k, 2], cov[k, 1]]]
        x = f.step([log["v"][k], log["omega"][k]], z, c)
        assert x[1] == expected["y_hat"][k], k
    f.reset()
    assert np.array_equal(f.state, [0.0, 0.0, 0.0])
    with pytest.raises(biotrack.InputError, match="u_cov"):
        f.step([1.0, 0.0], meas[1])  # this pose filter takes its input's covariance
    with pytest.raises(biotrack.InputError, match="no var_v,var_omega,cov_v_omega"):
        f.run(log["t"], np.column_stack([log["v"], log["omega"]]), meas)
    with pytest.raises(biotrack.InputError, match="1 of the 3"):
        f.step([0, 0], [1.0, np.nan, 0.0], np.zeros((2, 2)))
    with pytest.raises(biotrack.InputError, match="velocity_filter.type is none"):
        biotrack.Filter(source("configs/paper/circle_bb_bsmc.yaml"), "velocity")


def test_campaign_equals_campaign_and_merge(tmp_path):
    config = source("configs/campaign/circle_spread.yaml")
    sets = ["--set", "simulation.duration=2"]
    run_command("campaign", config, "--samples", 6, *sets, "--out", tmp_path / "parts", "-q")
    run_command("merge", tmp_path / "parts", "--out", tmp_path / "merged", "-q")
    expected = read_json(tmp_path / "merged" / "summary.json")
    seen = []
    got = biotrack.campaign(config, samples=6, threads=2, overrides={"simulation.duration": 2},
                            out=tmp_path / "py", progress=seen.append)
    table = got.pop("table")
    assert got == expected
    assert sorted(s["sample"] for s in seen) == list(range(6))
    assert [s["done"] for s in seen] == list(range(1, 7))
    merged = read_csv_any(tmp_path / "merged" / "campaign.csv")
    assert list(table) == list(merged)
    np.testing.assert_array_equal(table["ise.e1"], np.array(merged["ise.e1"], dtype=float))


def test_a_seed_given_as_an_override_stays_in_the_campaigns_commands(tmp_path):
    # {"seed": N} among the overrides is part of the campaign: the manifest's arguments (from
    # which merge and the replay commands are written) must carry it, or they name another one.
    got = biotrack.campaign(source("configs/campaign/circle_spread.yaml"), samples=2,
                            overrides={"seed": 5, "simulation.duration": 1}, out=tmp_path)
    manifest = read_json(tmp_path / "part-0-of-1.json")
    assert "seed=5" in manifest["arguments"], manifest["arguments"]
    assert "seed=5" in got["worst_samples"][0]["replay"]


def read_csv_any(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: [r[j] for r in rows[1:]] for j, name in enumerate(rows[0])}


def test_an_exception_in_a_progress_callback_stops_the_run_and_propagates():
    class Stop(Exception):
        pass

    def progress(p):
        raise Stop(p["done"])

    with pytest.raises(Stop):
        biotrack.campaign(source("configs/campaign/circle_spread.yaml"), samples=4,
                          overrides={"simulation.duration": 1}, progress=progress)


def test_a_stopped_campaign_keeps_its_rows_and_resumes(tmp_path):
    """A campaign a progress callback stops keeps the samples it finished in out's part files;
    the same call again runs only the rest and gives the table of an uninterrupted run."""
    config = source("configs/campaign/circle_spread.yaml")
    kw = dict(samples=6, overrides={"simulation.duration": 1})

    class Stop(Exception):
        pass

    def progress(p):
        if p["done"] >= 2:
            raise Stop()

    with pytest.raises(Stop):
        biotrack.campaign(config, out=tmp_path / "c", progress=progress, **kw)
    kept = (tmp_path / "c" / "part-0-of-1.csv").read_text().splitlines()
    assert 1 + 2 <= len(kept) < 1 + 6  # the header and at least the two done, not all six
    seen = []
    resumed = biotrack.campaign(config, out=tmp_path / "c",
                                progress=lambda p: seen.append(p["sample"]), **kw)
    assert len(seen) == 6 - (len(kept) - 1)  # only the samples not kept ran
    fresh = biotrack.campaign(config, out=tmp_path / "f", **kw)
    assert (tmp_path / "c" / "campaign.csv").read_text() == \
        (tmp_path / "f" / "campaign.csv").read_text()
    assert resumed["failures"] == fresh["failures"]


# ---- the GIL -------------------------------------------------------------------------------


def test_two_threads_run_at_once():
    """While one thread is inside a campaign (C++), another thread's simulations finish: their
    completions interleave with the campaign's progress calls. Were the GIL held by the C++
    code, every one of the other thread's completions would come before the campaign's first
    call or after its last. No clock is read: only the order of the events. On a loaded machine
    a short campaign can finish while the other thread waits for a core, so up to three
    campaigns, each longer: with the GIL held, none of them would ever interleave."""

    def attempt(duration):
        events = []
        lock = threading.Lock()
        done = threading.Event()

        def campaign():
            try:
                biotrack.campaign(source("configs/campaign/circle_spread.yaml"), samples=8,
                                  overrides={"simulation.duration": duration},
                                  progress=lambda p: events.append("campaign"))
            finally:
                done.set()

        t = threading.Thread(target=campaign)
        t.start()
        while not done.is_set():
            biotrack.simulate(CIRCLE, {"simulation.duration": 1.0})
            with lock:
                events.append("simulate")
        t.join()
        assert events.count("campaign") == 8
        first = events.index("campaign")
        last = len(events) - 1 - events[::-1].index("campaign")
        return events, "simulate" in events[first:last]

    for duration in (4, 20, 60):
        events, interleaved = attempt(duration)
        if interleaved:
            return
    assert interleaved, events


def test_tune_reports_progress_and_a_raising_callback_stops_it(tmp_path):
    path = tmp_path / "problem.yaml"
    path.write_text(MARGIN_PROBLEM.format(base=CIRCLE))
    seen = []
    tuned = biotrack.tune(path, threads=1, out=tmp_path / "out", progress=seen.append)
    assert seen and seen[-1]["evaluations"] == tuned["evaluations"]
    assert {"evaluations", "max_evaluations", "best_cost", "feasible", "phase"} <= set(seen[-1])
    # out= writes the command's files; tuning.json is the returned object.
    on_disk = read_json(tmp_path / "out" / "tuning.json")
    assert on_disk["final_cost"] == tuned["final_cost"]
    assert (tmp_path / "out" / "tuned.yaml").read_text() == tuned["tuned_config_yaml"]

    class Stop(Exception):
        pass

    def stop(p):
        raise Stop()

    with pytest.raises(Stop):
        biotrack.tune(path, threads=1, progress=stop)


def test_every_function_raises_the_commands_message(tmp_path):
    problem = tmp_path / "problem.yaml"
    problem.write_text(MARGIN_PROBLEM.format(base=CIRCLE).replace("objective:", "objectiv:"))
    cases = [
        (["evaluate", problem], lambda: biotrack.evaluate(problem)),
        (["tune", problem, "--out", tmp_path / "t"], lambda: biotrack.tune(problem)),
        (["verify", problem, "--disturbance-bound", "0.5,0.5", "--out", tmp_path / "v"],
         lambda: biotrack.verify(problem, disturbance_bound=(0.5, 0.5))),
        (["fit-noise", CIRCLE, "--model", "pose", "--out", tmp_path / "f"],
         lambda: biotrack.fit_noise(CIRCLE, model="pose")),
        (["campaign", CIRCLE, "--out", tmp_path / "c"], lambda: biotrack.campaign(CIRCLE)),
    ]
    for args, call in cases:
        r = run_command(*args, check=False)
        assert r.returncode == 1, args
        with pytest.raises(biotrack.InputError) as e:
            call()
        assert r.stderr.strip() == "error: " + str(e.value), args


# ---- the runtime controller ------------------------------------------------------------------
def _measurements(run):
    tr = run.trajectory
    return np.column_stack([tr[k] for k in ("x_meas", "y_meas", "theta_meas", "v_meas",
                                            "omega_meas")])


def test_the_controller_gives_the_sampled_runs_torques():
    # The loop of `simulate` steps this very class with the noisy measurements it records: fed
    # the same measurements at the same times, it returns the same torques (the same code and
    # data: equal up to nothing; 1e-12 N m allows a last-bit difference in the reference times).
    run = biotrack.simulate(NOISY_LINE, {"simulation.duration": 3.0})
    z = _measurements(run)
    t = run.trajectory["t"]
    c = biotrack.Controller(NOISY_LINE, {"simulation.duration": 3.0})
    assert c.period == 0.01 and c.has_reference
    tau = np.array([c.step(t[k], z[k]) for k in range(len(t))])
    np.testing.assert_allclose(tau[:, 0], run.trajectory["tau_l"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(tau[:, 1], run.trajectory["tau_r"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(c.estimate[3], run.trajectory["v_hat"][-1], rtol=0, atol=1e-12)


def test_the_controller_of_an_export_is_the_configs(tmp_path):
    out = tmp_path / "tracker.json"
    run_command("export", NOISY_LINE, "--format", "json", "--out", out, "-q")
    run = biotrack.simulate(NOISY_LINE, {"simulation.duration": 1.0})
    z, t = _measurements(run), run.trajectory["t"]
    a = biotrack.Controller(NOISY_LINE)
    b = biotrack.Controller.from_export(out)
    for k in range(len(t)):
        np.testing.assert_array_equal(a.step(t[k], z[k]), b.step(t[k], z[k]))


def test_a_refused_step_raises_with_its_status_and_changes_nothing():
    run = biotrack.simulate(NOISY_LINE, {"simulation.duration": 0.5})
    z, t = _measurements(run), run.trajectory["t"]
    a, b = biotrack.Controller(NOISY_LINE), biotrack.Controller(NOISY_LINE)
    for k in range(len(t)):
        if k == 20:
            bad = z[k].copy()
            bad[1] = np.nan  # part of the pose missing: not a dropout, a broken reading
            with pytest.raises(biotrack.StepRefused) as e:
                a.step(t[k], bad)
            assert e.value.status == 3 and isinstance(e.value, biotrack.InputError)
            with pytest.raises(biotrack.StepRefused) as e:
                a.step(t[k - 1], z[k])  # time not advancing
            assert e.value.status == 2
        np.testing.assert_array_equal(a.step(t[k], z[k]), b.step(t[k], z[k]))
    # A dropout (the pose's three all NaN) is accepted: the pose filter predicts.
    drop = np.array([np.nan, np.nan, np.nan, z[-1][3], z[-1][4]])
    assert np.all(np.isfinite(a.step(t[-1] + 0.01, drop)))
    a.reset()
    b = biotrack.Controller(NOISY_LINE)
    np.testing.assert_array_equal(a.step(t[0], z[0]), b.step(t[0], z[0]))
    with pytest.raises(biotrack.InputError):
        a.step(0.5, [1.0, 2.0])


def test_a_huge_key_gives_a_short_message():
    # A dict key of ten million characters: the message quotes its start and its length.
    with pytest.raises(biotrack.InputError, match=r"\(10000006 characters\): unknown key") as e:
        biotrack.simulate({"robot": {"k" * 10**7: 5.0}})
    assert len(str(e.value)) < 1000


def test_ctrl_c_stops_a_long_verify_and_the_next_one_is_clean():
    """Ctrl-C during verify raises KeyboardInterrupt within a run's output row, not when verify
    ends: its Lyapunov check simulates the config's own loop over the whole duration, here the
    1e6 s run of the test below (`biotrack verify` on it had not ended after 25 s on this machine),
    so the bound is one it cannot meet by finishing."""
    import os
    import signal
    import time
    c = yaml.safe_load(open(source("configs/paper/circle_bb_bsmc.yaml")))
    c["simulation"] = dict(c.get("simulation") or {}, duration=1e6, sample_time=10.0)
    paper = source("configs/paper/circle_bb_bsmc.yaml")
    before = biotrack.verify(paper, (0.5, 0.5))
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        biotrack.verify(c, (0.5, 0.5))
    assert time.monotonic() - start < 19.0
    # Nothing of the stopped verify stays behind (the stop request ends with its call): the same
    # report, number for number (verify.json holds no times).
    assert biotrack.verify(paper, (0.5, 0.5)) == before


def test_ctrl_c_stops_a_long_simulate_and_the_next_run_is_clean():
    """Ctrl-C during simulate raises KeyboardInterrupt at the run's next output row, not when the
    run ends. The run (the paper circle over 1e6 s, continuous) took 31.9 s uninterrupted (as a command) on
    this machine; the bound, half of that, is one it cannot meet by finishing."""
    import os
    import signal
    import time
    c = yaml.safe_load(open(source("configs/paper/circle_bb_bsmc.yaml")))
    c["simulation"] = dict(c.get("simulation") or {}, duration=1e6, sample_time=10.0)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        biotrack.simulate(c)
    assert time.monotonic() - start < 19.0
    assert biotrack.simulate(source("configs/paper/circle_bb_bsmc.yaml")).status == "ok"
