"""Campaigns and robust tuning beyond one process from Python: shards and merge as the command's,
and a campaign and a robust tuning on a dask.distributed cluster (a LocalCluster bound to
127.0.0.1 with two worker processes, one of them killed midway), each against the command's
result, byte for byte."""
import json
import os
import re
import signal
import threading
import time

import pytest

import biotrack
from conftest import read_json, run_command, source

CONFIG = source("configs/campaign/circle_spread.yaml")


def one_process(tmp_path, samples, duration):
    """The command's campaign.csv of a one-process run."""
    out = tmp_path / "cli"
    run_command("campaign", CONFIG, "--samples", samples, "--set", "simulation.duration=%g" % duration,
                "--out", out, "-q")
    return (out / "campaign.csv").read_bytes()


def test_shards_and_merge_equal_the_commands(tmp_path):
    expected = one_process(tmp_path, 7, 2)
    parts = tmp_path / "parts"
    for i in range(3):
        seen = []
        r = biotrack.campaign(CONFIG, 7, overrides={"simulation.duration": 2}, shard=(i, 3), out=parts,
                              progress=seen.append)
        assert r["shard"] == "part-%d-of-3" % i
        assert r["samples"] == len(range(i, 7, 3))  # k mod 3 = i
        assert sorted(s["sample"] for s in seen) == list(range(i, 7, 3))
        assert {s["total"] for s in seen} == {r["samples"]}
        assert os.path.isfile(r["part_table"]) and os.path.isfile(r["part_manifest"])
    # The command merges the Python parts, and Python merges them, to the same bytes.
    run_command("merge", parts, "--out", tmp_path / "cli-merged", "-q")
    assert (tmp_path / "cli-merged" / "campaign.csv").read_bytes() == expected
    got = biotrack.merge(parts, out=tmp_path / "py-merged")
    assert (tmp_path / "py-merged" / "campaign.csv").read_bytes() == expected
    assert got["parts"] == 3 and len(got["table"]["sample"]) == 7
    # Parts of two builds merge with the command's warning, as a Python warning.
    manifest = json.loads((parts / "part-2-of-3.json").read_text())
    manifest["tool_version"] = "biotrack 0.0.9 (another build)"
    (parts / "part-2-of-3.json").write_text(json.dumps(manifest))
    with pytest.warns(UserWarning, match="different builds"):
        biotrack.merge(parts, out=tmp_path / "py-merged")
    # An absent part is named, and so is a shard of another count in the same folder.
    os.remove(parts / "part-1-of-3.csv")
    with pytest.raises(biotrack.InputError, match="shard 1 of 3 has no part files"):
        biotrack.merge(parts, out=tmp_path / "again")
    with pytest.raises(biotrack.InputError, match="shard"):
        biotrack.campaign(CONFIG, 7, overrides={"simulation.duration": 2}, shard=(0, 2), out=parts)
    for bad in [(3, 3), (0, 0), (1,), (0, None)]:
        with pytest.raises(biotrack.InputError, match="shard"):
            biotrack.campaign(CONFIG, 7, shard=bad, out=tmp_path / "bad")
    with pytest.raises(biotrack.InputError, match="out"):
        biotrack.campaign(CONFIG, 7, shard=(0, 2))
    with pytest.raises(biotrack.InputError, match="client"):
        biotrack.campaign(CONFIG, 7, shards=2, out=tmp_path / "bad")
    with pytest.raises(biotrack.InputError, match="out"):
        biotrack.merge(parts, out=None)


@pytest.fixture
def cluster():
    distributed = pytest.importorskip("distributed")  # Debian's python3-distributed (scripts/setup.sh)

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as c:
        with distributed.Client(c) as client:
            yield client


def test_a_campaign_on_a_cluster_equals_the_command_and_survives_a_killed_worker(tmp_path, cluster):
    # 96 samples of 200 s (about 40 ms each) in two shards, one per worker: each writes its part
    # table every 16 rows, so a shard seen with rows has about a second to go.
    expected = one_process(tmp_path, 96, 200)
    folder = tmp_path / "dask"
    result = {}

    def run():
        try:
            result["summary"] = biotrack.campaign(CONFIG, 96, overrides={"simulation.duration": 200},
                                                  client=cluster, shards=2, out=folder)
        except Exception as e:  # noqa: BLE001 - handed to the test's thread
            result["error"] = e

    t = threading.Thread(target=run)
    t.start()
    # Wait until a shard has written rows, then kill a worker: both run a shard (two tasks, two
    # workers, one thread each), and the campaign must be unfinished at the kill.
    tables = [folder / "part-0-of-2.csv", folder / "part-1-of-2.csv"]

    def rows():
        return sum(max(0, p.read_text().count("\n") - 1) for p in tables if p.is_file())

    deadline = time.time() + 120
    while time.time() < deadline and rows() == 0:
        time.sleep(0.01)
    assert rows() > 0, "no shard wrote a row within 120 s"
    pids = cluster.run(os.getpid)
    assert len(pids) == 2
    os.kill(list(pids.values())[0], signal.SIGKILL)
    assert rows() < 96 and t.is_alive(), "the campaign ended before the kill: nothing was tested"
    t.join(300)
    assert not t.is_alive()
    assert "error" not in result, result.get("error")
    assert (folder / "campaign.csv").read_bytes() == expected
    assert len(result["summary"]["table"]["sample"]) == 96
    # A second call finds every part done and merges the same bytes again.
    again = biotrack.campaign(CONFIG, 96, overrides={"simulation.duration": 200}, client=cluster,
                              shards=2, out=folder)
    assert (folder / "campaign.csv").read_bytes() == expected
    assert again["failures"] == result["summary"]["failures"]


def test_a_cluster_campaign_needs_a_shared_folder_and_no_shard(tmp_path, cluster):
    with pytest.raises(biotrack.InputError, match="out"):
        biotrack.campaign(CONFIG, 4, client=cluster)
    with pytest.raises(biotrack.InputError, match="shard"):
        biotrack.campaign(CONFIG, 4, client=cluster, shard=(0, 2), out=tmp_path / "x")


def robust_problem(tmp_path):
    """configs/tune/robust_paper.yaml on 3 samples of 10 s with 40 evaluations and no time cut (a
    max_time cut depends on the machine's speed, so it is not reproducible): about 1.5 s."""
    text = open(source("configs/tune/robust_paper.yaml")).read()
    text = text.replace("../paper/", source("configs/paper") + "/").replace("samples: 4", "samples: 3")
    text = re.sub(r"optimizer: .*", "optimizer: {algorithm: auto, max_evaluations: 40, max_time: 600, "
                  "seed: 1}", text)
    path = tmp_path / "robust.yaml"
    path.write_text(text)
    return path


class KillingClient:
    """The cluster's client, which at the fifth evaluation kills the worker of a task still in
    flight (the scheduler has it processing), so the search must have it run again."""

    def __init__(self, client):
        self.client, self.gathers, self.killed = client, 0, None

    def nthreads(self):
        return self.client.nthreads()

    def submit(self, *args, **kwargs):
        return self.client.submit(*args, **kwargs)

    def gather(self, futures):
        self.gathers += 1
        if self.gathers >= 5 and self.killed is None:
            keys = {f.key for f in futures}
            pids = self.client.run(os.getpid)
            deadline = time.time() + 5
            while time.time() < deadline and self.killed is None:
                if all(f.done() for f in futures):
                    break  # finished before it was seen in flight: the next evaluation tries
                for worker, processing in self.client.processing().items():
                    in_flight = keys & set(processing)
                    if in_flight and not all(f.done() for f in futures):
                        os.kill(pids[worker], signal.SIGKILL)
                        self.killed = (self.gathers, len(in_flight))
                        break
                time.sleep(0.01)
        return self.client.gather(futures)


def test_a_robust_tuning_on_a_cluster_ends_where_the_commands_does_through_a_killed_worker(
        tmp_path, cluster):
    problem = robust_problem(tmp_path)
    r = run_command("tune", problem, "--set", "simulation.duration=10", "--out", tmp_path / "cli",
                    "-q", check=False)
    assert r.returncode in (0, 2), r.stderr  # 2: the budget's result fails the final phase
    expected = read_json(tmp_path / "cli" / "tuning.json")
    assert expected["gradient_evaluations"] > 0  # the sensitivity runs go to the cluster too
    killing = KillingClient(cluster)
    tuned = biotrack.tune(problem, overrides={"simulation.duration": 10}, client=killing,
                          out=tmp_path / "dask")
    assert killing.killed, "no task was in flight to kill"
    for key in ["initial_cost", "final_cost", "evaluations", "gradient_evaluations", "feasible",
                "parameters", "constraints"]:
        assert tuned[key] == expected[key], key
    assert (tmp_path / "dask" / "tuned.yaml").read_bytes() == (tmp_path / "cli" / "tuned.yaml").read_bytes()
    # A client stopped midway (here by its progress callback) keeps its checkpoint: the search
    # continues from it to the same end.
    class Stop(Exception):
        pass

    def stop(p):
        if p["evaluations"] > 5:
            raise Stop()

    with pytest.raises(Stop):
        biotrack.tune(problem, overrides={"simulation.duration": 10}, client=cluster,
                      out=tmp_path / "stopped", progress=stop)
    cached = read_json(tmp_path / "stopped" / "checkpoint.json")["evaluations"]
    assert 5 < len(cached) < expected["evaluations"]
    resumed = biotrack.tune(problem, overrides={"simulation.duration": 10}, client=cluster,
                            out=tmp_path / "stopped", resume=True)
    assert resumed["final_cost"] == expected["final_cost"]
    assert resumed["parameters"] == expected["parameters"]
    with pytest.raises(biotrack.InputError, match="tasks"):
        biotrack.tune(problem, tasks=2)
    with pytest.raises(biotrack.InputError, match="tasks"):
        biotrack.tune(problem, client=cluster, tasks=0)


def test_a_worker_that_reads_another_problem_is_refused(tmp_path, cluster):
    problem = robust_problem(tmp_path)
    # The client's problem says 40 evaluations; the workers read the file after it changed.
    runs = biotrack._core.TuneRuns(str(problem), None, 0, 1)
    problem.write_text(problem.read_text().replace("[0.2, 0.15]", "[0.2, 0.25]"))
    with pytest.raises(biotrack.InputError, match="another problem"):
        cluster.submit(biotrack._tune_runs, str(problem), None, 1, runs.hash, 0,
                       [1.0] * 13, False, 0, 1, pure=False).result()
