#!/usr/bin/env python3
"""Writes N parameter sets of a tuning problem as JSON lines (the input of
`biotrack evaluate PROBLEM --params-file FILE`), spread uniformly within the problem's
`parameters:` bounds with a fixed seed, so that every run of the benchmark scores the same points.

    python3 bench/evaluate_points.py [PROBLEM] [N] [SEED] > points.jsonl

Defaults: configs/tune/paper.yaml, 40 points, seed 1. Each value is rounded to 6 significant
digits (the same text for every reader of the file).
"""
import json
import random
import sys

import yaml


def main():
    problem = sys.argv[1] if len(sys.argv) > 1 else "configs/tune/paper.yaml"
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 40
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    with open(problem) as f:
        params = yaml.safe_load(f)["parameters"]
    rng = random.Random(seed)
    for _ in range(n):
        point = {}
        for key, bounds in params.items():
            lo, hi = float(bounds[0]), float(bounds[1])
            point[key] = float(f"{rng.uniform(lo, hi):.6g}")
        print(json.dumps(point))


if __name__ == "__main__":
    main()
