"""Shared fixtures: the biotrack command under test and the source tree (from ctest's
environment, or the default build folder when pytest runs by hand)."""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE = pathlib.Path(os.environ.get("BIOTRACK_SOURCE_DIR",
                                     pathlib.Path(__file__).resolve().parents[2]))
BINARY = os.environ.get("BIOTRACK_BINARY", str(SOURCE / "build/app/biotrack"))


def source(rel):
    return str(SOURCE / rel)


def run_command(*args, check=True):
    """Runs the biotrack command; returns the CompletedProcess (text)."""
    r = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"biotrack {' '.join(map(str, args))} exited {r.returncode}:\n"
                             f"{r.stderr}")
    return r


def read_json(path):
    with open(path) as f:
        return json.load(f)


@pytest.fixture
def command():
    return run_command
