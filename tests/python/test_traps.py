"""The traps a new user fell into, each closed: Simulator from a path, the drives' signs and
torque constant in one place, documented feedback fields, metric names that exist, and
`set` that takes what `--set` takes."""
import inspect
import os
import pathlib
import re

import pytest

import baleka
from conftest import SOURCE, run_cli, scenario_path

JUMP = scenario_path("jump_table91.yaml")


def test_simulator_takes_a_path_as_run_and_hopper_env_do():
    for given in (JUMP, pathlib.Path(JUMP), baleka.load(JUMP)):
        sim = baleka.Simulator(given)
        sim.run_until(0.1)
        assert sim.time == pytest.approx(0.1)
    with pytest.raises(ValueError, match="no-such.yaml"):
        baleka.Simulator("no-such.yaml")
    sim = baleka.Simulator(baleka.load(JUMP, set={"duration_s": 0.01, "events": []}))
    sim.step(1000)
    assert sim.done
    with pytest.raises(ValueError, match="at its end"):
        sim.step(1)
    assert "physics steps" in baleka.Simulator.step.__doc__


def test_the_drive_conversions_are_the_controllers_own_and_invert():
    d = baleka.drive
    assert d.SIGNS == (-1.0, 1.0) and d.KT_NM_PER_A == 0.08 and d.COUNTS_PER_REV == 2000
    tau = (0.4, -1.2)
    i = d.currents_for_torques(tau)
    assert i == pytest.approx((-0.4 / 0.08, -1.2 / 0.08))
    assert d.torques_for_currents(i) == pytest.approx(tau)
    with pytest.raises(ValueError, match="two values"):
        d.currents_for_torques((1.0,))
    # The examples take their signs from here, not constants of their own.
    for name in ("python_joint_pd.py", "python_jump.py"):
        text = open(os.path.join(SOURCE, "examples", name)).read()
        assert "baleka.drive.currents_for_torques" in text, name
        assert not re.search(r"\b(SIGN|POLARITY|KT)\s*[,=]", text), name


def test_every_feedback_field_is_documented_in_its_docstring_and_the_python_page():
    page = open(os.path.join(SOURCE, "docs", "python.md")).read()
    fields = [n for n, v in inspect.getmembers(baleka.Feedback)
              if not n.startswith("_") and isinstance(v, property)]
    assert len(fields) >= 20
    for n in fields:
        assert getattr(baleka.Feedback, n).__doc__, n
        assert f"`{n}`" in page, n


def test_metric_names_in_the_docstrings_exist():
    known = set(baleka.metric_names())
    assert "apex_height_m" in known and "jump_height_m" not in known
    texts = [baleka.__doc__]
    for _, obj in inspect.getmembers(baleka):
        texts.append(getattr(obj, "__doc__", None))
        for _, member in inspect.getmembers(obj):
            texts.append(getattr(member, "__doc__", None))
    texts = [t for t in texts if isinstance(t, str)]
    used = set()
    for t in texts:
        used.update(re.findall(r"metrics\[['\"]([a-z0-9_]+)['\"]\]", t or ""))
    assert "apex_height_m" in used  # the module's own example
    assert used <= known, used - known


def test_load_set_takes_what_the_command_line_set_takes(cli, tmp_path):
    for key, value, text in (("events", [], "[]"),
                             ("metrics.launch_phases", ["launch"], "[launch]"),
                             ("initial", {"r_m": 0.3, "hip_height_m": 0.6}, None),
                             ("controller.initial_phase", None, "~")):
        s = baleka.load(JUMP, set={key: value})
        if text is None:
            continue
        p = run_cli(cli, "validate", JUMP, "--set", f"{key}={text}", "--print")
        assert p.returncode == 0, p.stderr
        assert s.to_yaml() == p.stdout, key
    assert baleka.load(JUMP, set={"events": []}).to_yaml().count("type: trigger") == 0
    with pytest.raises(TypeError, match="not a number"):
        baleka.load(JUMP, set={"duration_s": object()})


def test_step_counts_physics_steps_and_refuses_to_run_past_the_end():
    # tiny.yaml keeps the default physics rate, 5 kHz: ten steps are 2 ms.
    sim = baleka.Simulator(os.path.join(SOURCE, "tests", "data", "tiny.yaml"))
    t0 = sim.time
    sim.step(10)
    assert abs(sim.time - t0 - 10 * 0.0002) < 1e-9, (t0, sim.time)
    assert "physics steps" in baleka.Simulator.step.__doc__
    sim.run_until(0.4)
    assert sim.done
    with pytest.raises(ValueError, match="at its end"):
        sim.step(1)
    with pytest.raises(ValueError, match="after the run's end"):
        sim.run_until(0.5)
