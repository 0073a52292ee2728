"""Two threads simulating long runs against the same runs one after the other.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/threads_benchmark.py [DURATION] [REPEATS]

The GIL is released while the C++ simulator runs, so on a machine with two idle cores the two
threads take about half the serial time. Prints the best of REPEATS (default 3) of each.
"""

import pathlib
import sys
import threading
import time

import biotrack

ROOT = pathlib.Path(__file__).resolve().parents[2]
CONFIG = str(ROOT / "configs/paper/circle_bb_bsmc.yaml")
duration = float(sys.argv[1]) if len(sys.argv) > 1 else 2000.0
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 3
overrides = {"simulation.duration": duration}


def one():
    run = biotrack.simulate(CONFIG, overrides)
    assert run.ok, run.message


def serial():
    one()
    one()


def threaded():
    threads = [threading.Thread(target=one) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def best(f):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return min(times)


one()  # warm up
s, p = best(serial), best(threaded)
print(f"two {duration:g} s simulations of {CONFIG}: serial {s:.3f} s, two threads {p:.3f} s, "
      f"speed-up {s / p:.2f}x (best of {repeats})")
