"""The Python examples of docs/python.md and the README run as they are written."""
import os
import re

import pytest

from conftest import SOURCE


def python_blocks(name):
    text = open(os.path.join(SOURCE, name)).read()
    return re.findall(r"```python\n(.*?)```", text, re.S)


@pytest.fixture
def clone(tmp_path, monkeypatch):
    """A working directory that looks like the top of a clone, as the examples assume."""
    for name in ("scenarios", "examples", "models", "calibrations"):
        (tmp_path / name).symlink_to(os.path.join(SOURCE, name))
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_the_python_page_examples_run(clone):
    blocks = python_blocks("docs/python.md")
    assert len(blocks) == 2
    first = {}
    exec(blocks[0], first)
    assert 0.38 < first["res"].metrics["apex_height_m"] < 0.43
    second = {}
    exec(blocks[1], second)
    assert abs(second["res"].trajectory["r"][-1] - 0.32) < 0.01


def test_the_readme_controller_runs(clone, capsys):
    blocks = python_blocks("README.md")
    assert len(blocks) == 1
    scope = {}
    exec(blocks[0], scope)
    assert abs(scope["res"].trajectory["r"][-1] - 0.32) < 0.01
    out = capsys.readouterr().out
    assert "r at the end: 0.3" in out
    # The jump with the scenario's set events dropped: it ran, and the PD never launched.
    assert scope["hop"].status == "done" and "launches: 0" in out
