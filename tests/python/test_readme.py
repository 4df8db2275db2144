"""The README's Python examples run as they are written."""
import os
import re

from conftest import SOURCE


def readme_python_blocks():
    text = open(os.path.join(SOURCE, "README.md")).read()
    section = text.split("\n## Python\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_the_readme_examples_run(tmp_path, monkeypatch):
    for name in ("scenarios", "examples", "models", "calibrations"):
        (tmp_path / name).symlink_to(os.path.join(SOURCE, name))
    monkeypatch.chdir(tmp_path)
    blocks = readme_python_blocks()
    assert len(blocks) == 2
    first = {}
    exec(blocks[0], first)
    assert 0.38 < first["res"].metrics["apex_height_m"] < 0.43
    second = {}
    exec(blocks[1], second)
    assert abs(second["res"].trajectory["r"][-1] - 0.32) < 0.01
