"""load() and run(): the same numbers as the command-line tool, and its error messages."""
import json
import math
import os

import numpy as np
import pytest

import baleka
from conftest import as_float, read_csv, run_cli, scenario_path


def test_trajectory_equals_the_cli_value_for_value(cli, tmp_path):
    path = scenario_path("jump_table91.yaml")
    out = tmp_path / "cli"
    done = run_cli(cli, "run", path, "--out", str(out), "--set", "duration_s=1.2", "--capture")
    assert done.returncode == 0, done.stderr
    res = baleka.run(baleka.load(path, set={"duration_s": 1.2}), capture=True)
    csv = read_csv(out / "trajectory.csv")
    traj = res.trajectory
    assert list(traj) == list(csv)
    assert len(traj["t"]) == len(csv["t"]) == 240
    assert list(traj["phase"]) == csv["phase"]
    for name, column in csv.items():
        if name == "phase":
            continue
        want = np.array([as_float(v) for v in column])
        # Exactly: the CSV holds each double as the shortest text that reads back to it.
        np.testing.assert_array_equal(traj[name], want, err_msg=name)
    summary = json.loads((out / "summary.json").read_text())
    assert res.metrics == summary["metrics"]
    assert res.hops == summary["hops"]
    # The bus frames are bus.csv's.
    bus = read_csv(out / "bus.csv")
    assert len(res.bus["t_start_ns"]) == len(bus["t_start_ns"]) > 1000
    assert [int(v) for v in bus["t_end_ns"][:50]] == list(res.bus["t_end_ns"][:50])
    assert [b.hex().upper() for b in res.bus["bytes"][:50]] == bus["bytes"][:50]


def test_write_gives_the_cli_files_byte_for_byte(cli, tmp_path):
    path = scenario_path("spring_damper_ks100.yaml")
    assert run_cli(cli, "run", path, "--out", str(tmp_path / "cli")).returncode == 0
    res = baleka.run(path, out=tmp_path / "py")
    for name in ("trajectory.csv", "summary.json", "scenario.resolved.yaml", "state.csv"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert (tmp_path / "py" / "plots").is_dir()
    # write() again into its own earlier result replaces it; into a stranger's folder it refuses.
    res.write(tmp_path / "py")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    with pytest.raises(FileExistsError, match="not a baleka result"):
        res.write(tmp_path / "mine")
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep me"


def test_check_gives_the_expect_verdicts():
    res = baleka.run(scenario_path("spring_damper_ks100.yaml"))
    verdicts = res.check()
    assert [v["metric"] for v in verdicts] == ["natural_frequency_rad_s", "min_leg_radius_m"]
    assert all(v["passed"] for v in verdicts)
    # The regression guard: halving the spring moves the frequency out of its bound.
    weak = baleka.run(baleka.load(scenario_path("spring_damper_ks100.yaml"),
                                  set={"controller.phases.0.radial.ks": 50}))
    assert not weak.check()[0]["passed"]


def test_keys_and_to_yaml_reload_to_the_same_scenario(tmp_path):
    s = baleka.load(scenario_path("jump_table91.yaml"),
                    set={"drive.peak_current_a": 40, "seed": 7, "bus.ideal": False})
    keys = s.keys
    assert keys["drive.peak_current_a"] == 40.0 and isinstance(keys["drive.peak_current_a"], float)
    assert keys["seed"] == 7 and keys["bus.ideal"] is False
    assert keys["controller.name"] == "virtual_model"
    assert "initial.hip_height_m" not in keys  # optional, and this scenario gives none
    again = tmp_path / "again.yaml"
    again.write_text(s.to_yaml())
    assert baleka.load(again).keys == keys


@pytest.mark.parametrize("text, line, key", [
    ("name: x\nduration_s: -1\n", 2, "duration_s"),
    ("name: x\ndrive:\n  peak_current_a: lots\n", 3, "drive.peak_current_a"),
    ("name: x\nno_such_key: 1\n", 2, "no_such_key"),
])
def test_bad_input_raises_with_file_line_and_key(tmp_path, text, line, key):
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(baleka.ScenarioError) as e:
        baleka.load(bad)
    assert str(e.value).startswith(f"{bad}:{line}: {key}:")
    assert isinstance(e.value, ValueError)


def test_bad_set_is_the_clis_message(cli):
    path = scenario_path("jump_table91.yaml")
    with pytest.raises(baleka.ScenarioError) as e:
        baleka.load(path, set={"drive.peak_current_a": -4})
    done = run_cli(cli, "validate", path, "--set", "drive.peak_current_a=-4")
    assert done.returncode == 2
    assert str(e.value) in done.stderr


def test_a_missing_file_names_it(tmp_path):
    with pytest.raises(baleka.ScenarioError, match="nothing.yaml"):
        baleka.load(tmp_path / "nothing.yaml")
