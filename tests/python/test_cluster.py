"""Campaigns beyond one process from Python: shards and merge as the command's, and a campaign on
a dask.distributed cluster (a LocalCluster bound to 127.0.0.1 with two worker processes, one of
them killed midway), each against the command's campaign.csv, byte for byte."""
import os
import signal
import threading
import time

import pytest

import biotrack
from conftest import run_command, source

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
        r = biotrack.campaign(CONFIG, 7, overrides={"simulation.duration": 2}, shard=(i, 3), out=parts)
        assert r["shard"] == "part-%d-of-3" % i
        assert r["samples"] == len(range(i, 7, 3))  # k mod 3 = i
        assert os.path.isfile(r["part_table"]) and os.path.isfile(r["part_manifest"])
    # The command merges the Python parts, and Python merges them, to the same bytes.
    run_command("merge", parts, "--out", tmp_path / "cli-merged", "-q")
    assert (tmp_path / "cli-merged" / "campaign.csv").read_bytes() == expected
    got = biotrack.merge(parts, out=tmp_path / "py-merged")
    assert (tmp_path / "py-merged" / "campaign.csv").read_bytes() == expected
    assert got["parts"] == 3 and len(got["table"]["sample"]) == 7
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


@pytest.fixture
def cluster():
    import distributed  # Debian's python3-distributed (scripts/setup.sh)

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, silence_logs=40) as c:
        with distributed.Client(c) as client:
            yield client


def test_a_campaign_on_a_cluster_equals_the_command_and_survives_a_killed_worker(tmp_path, cluster):
    # 96 samples of 100 s in two shards: each worker writes its part table every 16 rows.
    expected = one_process(tmp_path, 96, 100)
    folder = tmp_path / "dask"
    result = {}

    def run():
        try:
            result["summary"] = biotrack.campaign(CONFIG, 96, overrides={"simulation.duration": 100},
                                                  client=cluster, shards=2, out=folder)
        except Exception as e:  # noqa: BLE001 - handed to the test's thread
            result["error"] = e

    t = threading.Thread(target=run)
    t.start()
    # Wait until a shard has written rows, then kill the worker process running it.
    deadline = time.time() + 120
    part = None
    while time.time() < deadline and part is None:
        for name in ("part-0-of-2.csv", "part-1-of-2.csv"):
            p = folder / name
            if p.is_file() and p.read_text().count("\n") > 1:
                part = name
        time.sleep(0.01)
    assert part is not None, "no shard wrote a row within 120 s"
    pids = cluster.run(os.getpid)
    killed = list(pids.values())[0]
    os.kill(killed, signal.SIGKILL)
    t.join(300)
    assert not t.is_alive()
    assert "error" not in result, result.get("error")
    assert (folder / "campaign.csv").read_bytes() == expected
    assert len(result["summary"]["table"]["sample"]) == 96
    # A second call finds every part done and merges the same bytes again.
    again = biotrack.campaign(CONFIG, 96, overrides={"simulation.duration": 100}, client=cluster,
                              shards=2, out=folder)
    assert (folder / "campaign.csv").read_bytes() == expected
    assert again["failures"] == result["summary"]["failures"]


def test_a_cluster_campaign_needs_a_shared_folder_and_no_shard(tmp_path, cluster):
    with pytest.raises(biotrack.InputError, match="out"):
        biotrack.campaign(CONFIG, 4, client=cluster)
    with pytest.raises(biotrack.InputError, match="shard"):
        biotrack.campaign(CONFIG, 4, client=cluster, shard=(0, 2), out=tmp_path / "x")
