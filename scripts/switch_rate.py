#!/usr/bin/env python3
"""The fraction of samples on which a filter switched, from `biotrack filter`'s estimates.csv.

usage: scripts/switch_rate.py [--after T] DIR_OR_CSV [...]

Prints per file the switched samples and their fraction over t >= T (default 0), then the pooled
fraction over all files. The fraction to compare with: 1 - (1 - 2 (1 - Phi(c)))^d for d channels
at the switch threshold c (0.60 % for the pose filter's 3 channels at c = 3.09, the paper's
threshold; 0.019 % at the ASIF/AESIF default c = 4).
"""
import csv
import os
import sys


def main(args):
    after = 0.0
    if args[:1] == ["--after"]:
        try:
            after = float(args[1])
        except (IndexError, ValueError):
            sys.exit("--after: expected a time [s]")
        args = args[2:]
    if not args:
        sys.exit(__doc__)
    total = switched = 0
    for a in args:
        path = os.path.join(a, "estimates.csv") if os.path.isdir(a) else a
        with open(path) as f:
            rows = [r for r in csv.DictReader(f) if float(r["t"]) >= after]
        if not rows:
            sys.exit(f"{path}: no rows at t >= {after}")
        n = sum(r["switched"] == "1" for r in rows)
        print(f"{path}: {n} of {len(rows)} samples switched ({100 * n / len(rows):.3f} %)")
        total += len(rows)
        switched += n
    print(f"all: {switched} of {total} samples switched ({100 * switched / total:.3f} %)")


if __name__ == "__main__":
    main(sys.argv[1:])
