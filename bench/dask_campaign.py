#!/usr/bin/env python3
"""A campaign on a two-worker dask LocalCluster against `biotrack campaign --threads 2` on the
same machine: wall times, and whether the two campaign.csv files are the same bytes.

usage: PYTHONPATH=build/python /usr/bin/python3 bench/dask_campaign.py [SAMPLES] [BINARY]
"""
import shutil
import subprocess
import sys
import tempfile
import time

import distributed

import biotrack

CONFIG = "configs/campaign/circle_spread.yaml"

if __name__ == "__main__":  # the workers re-import this file
    samples = int(sys.argv[1]) if len(sys.argv) > 1 else 2400
    binary = sys.argv[2] if len(sys.argv) > 2 else "build/app/biotrack"
    work = tempfile.mkdtemp(prefix="biotrack-dask-bench-")
    try:
        t = time.time()
        subprocess.run([binary, "campaign", CONFIG, "--samples", str(samples), "--threads", "2", "-q",
                        "--out", work + "/cli"], check=True)
        cli = time.time() - t
        t = time.time()
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                      host="127.0.0.1", dashboard_address=None, silence_logs=40) as c:
            with distributed.Client(c) as client:
                start = time.time() - t
                t = time.time()
                biotrack.campaign(CONFIG, samples, client=client, out=work + "/dask")
                run = time.time() - t
        same = open(work + "/cli/campaign.csv", "rb").read() == open(work + "/dask/campaign.csv", "rb").read()
        print("%d samples: biotrack campaign --threads 2 %.2f s; dask, 2 workers %.2f s (+%.2f s to start "
              "the cluster); campaign.csv the same bytes: %s" % (samples, cli, run, start, same))
    finally:
        shutil.rmtree(work, ignore_errors=True)
