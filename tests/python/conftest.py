"""Shared fixtures: the source tree, the command-line tool, and a shortened scenario."""
import csv
import math
import os
import subprocess
import sys

import pytest

SOURCE = os.environ.get("BALEKA_SOURCE_DIR",
                        os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
sys.path.insert(0, os.path.join(SOURCE, "examples"))


@pytest.fixture
def source():
    return SOURCE


@pytest.fixture
def cli():
    path = os.environ.get("BALEKA_CLI")
    if not path:
        pytest.skip("BALEKA_CLI is not set (ctest sets it)")
    return path


def scenario_path(name):
    return os.path.join(SOURCE, "scenarios", name)


def read_csv(path):
    """A CSV as {column: list of str} in file order ('#' comment lines skipped, as the first
    line of a `baleka log` file)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(ln for ln in f if not ln.startswith("#")))
    return {name: [r[k] for r in rows[1:]] for k, name in enumerate(rows[0])}


def as_float(text):
    return math.nan if text == "" else float(text)


def run_cli(cli, *args):
    return subprocess.run([cli, *args], capture_output=True, text=True)
