#!/usr/bin/env python3
"""A robust tuning on a two-worker dask LocalCluster against `biotrack tune --threads 2` on the
same machine: wall times, and whether the two searches ended on the same result (tuned.yaml's
bytes, the final cost).

usage: PYTHONPATH=build/python /usr/bin/python3 bench/dask_tune.py [PROBLEM] [BINARY]
"""
import json
import shutil
import subprocess
import sys
import tempfile
import time

import distributed

import biotrack

if __name__ == "__main__":  # the workers re-import this file
    problem = sys.argv[1] if len(sys.argv) > 1 else "configs/tune/robust_paper.yaml"
    binary = sys.argv[2] if len(sys.argv) > 2 else "build/app/biotrack"
    work = tempfile.mkdtemp(prefix="biotrack-dask-tune-")
    try:
        t = time.time()
        r = subprocess.run([binary, "tune", problem, "--threads", "2", "-q", "--out", work + "/cli"])
        if r.returncode not in (0, 2):  # 2: a result that fails the final phase, still a result
            sys.exit(r.returncode)
        cli = time.time() - t
        t = time.time()
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                      host="127.0.0.1", dashboard_address=None, silence_logs=40) as c:
            with distributed.Client(c) as client:
                start = time.time() - t
                t = time.time()
                tuned = biotrack.tune(problem, client=client, out=work + "/dask")
                run = time.time() - t
        expected = json.load(open(work + "/cli/tuning.json"))
        same = (open(work + "/cli/tuned.yaml", "rb").read() == open(work + "/dask/tuned.yaml", "rb").read()
                and tuned["final_cost"] == expected["final_cost"])
        print("%s, %d evaluations: biotrack tune --threads 2 %.2f s; dask, 2 workers %.2f s (+%.2f s to "
              "start the cluster); the same result: %s" % (problem, tuned["evaluations"], cli, run,
                                                            start, same))
    finally:
        if "--keep" not in sys.argv:
            shutil.rmtree(work, ignore_errors=True)
