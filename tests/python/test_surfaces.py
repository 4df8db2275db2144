"""One test for all surfaces: every way of running the robot is the same recorded session.

Each surface takes the inputs it has: `baleka view --script` (in a real window under Xvfb) and
Simulator a trigger, a push, a gain change by phase name and bad values; HopperEnv actions in
and out of its box; `baleka serve` PC-link packets. Where two surfaces take the same input they
must treat it alike, with the same message for the same bad value; every run of a built-in
controller writes a scenario.resolved.yaml that `baleka run` reruns byte for byte; a run with a
Python controller records the controller, and `baleka run` of it refuses it; and the session's
step has one caller in the sources.
"""
import json
import os
import re
import shutil
import subprocess

import numpy as np
import pytest

import baleka
from baleka import pclink
from conftest import SOURCE, run_cli, scenario_path

JUMP = scenario_path("jump_table91.yaml")
TRIGGER = "  - {t_s: 0.6, type: trigger}\n"
# The inputs both view --script and Simulator take: time, action, arguments.
INPUTS = [(0.6, "trigger", ()), (1.0, "push", (-40.0, 0.1)),
          (1.2, "set", ("controller.phases.stance.r_cmd", 0.27)),
          (1.3, "set", ("controller.phases.landing.radial.ks", 800.0))]
# Bad values of the same kinds, and what is wrong with each.
BAD = [("set", ("controller.phases.0.radial.ks", -1e6), "out of range for"),
       ("set", ("controller.phases.lunch.r_cmd", 0.3), "no phase 'lunch' (the phases: 0 stance"),
       ("set", ("controller.phases.launch.radial.kz", 1.0), "has no setting"),
       ("push", (-40.0, 0.0), "needs a duration > 0 s")]
FILES = ("trajectory.csv", "summary.json")


def standing_jump(tmp_path):
    """The jump without its own trigger (the surfaces give it), 2.5 s long."""
    text = open(JUMP).read()
    assert TRIGGER in text
    path = tmp_path / "stand.yaml"
    path.write_text(text.replace(TRIGGER, "").replace("duration_s: 3.0", "duration_s: 2.5"))
    assert "duration_s: 2.5" in path.read_text()
    return path


def script_line(t, action, args):
    return " ".join([f"{t}", action, *[str(a) for a in args]])


def view(cli, *args):
    if not shutil.which("xvfb-run"):
        pytest.skip("xvfb-run is not installed")
    # -noreset: a server that resets as its last client leaves signals xvfb-run, which may
    # then break off its clean-up and exit 5 whatever the view's exit code was.
    return subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x720x24 -noreset", cli, "view",
                           *args],
                          capture_output=True, text=True, timeout=300)


def simulator_input(sim, action, args):
    if action == "trigger":
        sim.trigger()
    elif action == "push":
        sim.push(*args)
    else:
        sim.set(*args)


def read(path):
    with open(path, "rb") as f:
        return f.read()


def reruns_byte_for_byte(cli, run_dir, tmp_path, name):
    rerun = tmp_path / f"{name}_rerun"
    p = run_cli(cli, "run", str(run_dir / "scenario.resolved.yaml"), "--out", str(rerun))
    assert p.returncode == 0, p.stderr
    for f in FILES:
        assert read(run_dir / f) == read(rerun / f), f"{name}: {f}"


def test_view_and_simulator_take_the_same_inputs_alike_and_rerun(cli, tmp_path):
    stand = standing_jump(tmp_path)
    script = tmp_path / "inputs.txt"
    script.write_text("".join(script_line(*i) + "\n" for i in INPUTS))
    p = view(cli, str(stand), "--speed", "0", "--no-plots", "--script", str(script), "--out",
             str(tmp_path / "view"))
    assert p.returncode == 0, p.stdout + p.stderr

    sim = baleka.Simulator(baleka.load(stand))
    for t, action, args in INPUTS:
        sim.run_until(t)
        simulator_input(sim, action, args)
    sim.run_until(2.5)
    sim.result().write(tmp_path / "sim", plots=False)

    # The two surfaces agree where their inputs coincide: the same trajectory and metrics.
    for f in FILES:
        assert read(tmp_path / "view" / f) == read(tmp_path / "sim" / f), f
    summary = json.loads(read(tmp_path / "sim" / "summary.json"))
    assert summary["metrics"]["apex_height_m"] > 0.3  # the trigger started a jump
    # Each record reruns to the same files.
    reruns_byte_for_byte(cli, tmp_path / "view", tmp_path, "view")
    reruns_byte_for_byte(cli, tmp_path / "sim", tmp_path, "sim")

    # The same bad value gets the same message from both; nothing was run or written.
    for k, (action, args, what) in enumerate(BAD):
        bad = tmp_path / f"bad{k}.txt"
        bad.write_text(script_line(0.5, action, args) + "\n")
        p = view(cli, str(stand), "--speed", "0", "--no-plots", "--script", str(bad), "--out",
                 str(tmp_path / f"bad_view{k}"))
        assert p.returncode == 2, p.stderr
        m = re.search(re.escape(str(bad)) + r":1: (.*)", p.stderr)
        assert m, p.stderr
        sim = baleka.Simulator(baleka.load(stand))
        sim.run_until(0.5)
        with pytest.raises(ValueError) as e:
            simulator_input(sim, action, args)
        assert str(e.value) == m.group(1)
        assert what in str(e.value)
        assert not sim.result().scenario.to_yaml().count("recorded_inputs: inputs.csv")


def test_hopper_env_clips_an_action_outside_its_box_and_refuses_one_that_is_no_number():
    env = baleka.HopperEnv(baleka.load(JUMP, set={"duration_s": 0.5, "events": "[]"}),
                           action="virtual_model")
    env.reset(seed=1)
    low, high = env.action_space.low, env.action_space.high
    inside = (low + high) / 2
    _, _, _, _, info = env.step(inside)
    assert info["action_clipped"] is False and np.array_equal(info["action"], inside)
    outside = high * 2 + 1
    _, _, _, _, info = env.step(outside)
    assert info["action_clipped"] is True and np.array_equal(info["action"], high)
    with pytest.raises(ValueError, match="finite number"):
        env.step(np.full(6, np.nan))
    # The box of a gain never reaches past what the scenario's phases accept for it.
    ks = baleka.load(JUMP).keys
    assert low[0] >= 0.15 and high[0] <= 0.45  # r_cmd, as controller.phases.*.r_cmd
    assert ks["controller.rate_hz"] == 200


def test_serve_takes_pc_packets_and_its_record_reruns(cli, tmp_path):
    # PC-link floats have no range, and every packet stops control as on the rig: serve refuses
    # only what the firmware refuses (a bad CRC), and counts it.
    out = tmp_path / "serve"
    proc = subprocess.Popen([cli, "serve", os.path.join(SOURCE, "examples", "pc_link_bench.yaml"),
                             "--tcp", "0", "--lockstep", "--quiet", "--out", str(out),
                             "--set", "duration_s=2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert " on " in line, line + proc.stderr.read()
        with pclink.Link(line.split(" on ")[1].split(" ")[0], timeout=10) as link:
            for k in range(380):
                assert link.read() is not None, k
                if k == 210:  # after the firmware's first second
                    link.write_enable()
                elif k == 212:
                    link.bridge_enable()
                elif k == 214:
                    link.start(r_cmd=0.30, k_r=1.0, ks_r=800.0, kd_r=20.0)
                elif k == 300:
                    bad = bytearray(pclink.encode_command(30, link.gains, status=4))
                    bad[25] ^= 0x40
                    link._io.write(bytes(bad))  # a wrong CRC
            while link.read(timeout=2) is not None:
                pass
        assert proc.wait(timeout=120) == 0, proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
    metrics = json.loads(read(out / "summary.json"))["metrics"]
    assert metrics["pc_packets"] >= 3 and metrics["pc_rejected"] >= 1
    reruns_byte_for_byte(cli, out, tmp_path, "serve")


class JointPD(baleka.Controller):
    """The README's joint-space PD: no phases, no settings."""

    def __init__(self):
        super().__init__()
        self.target = baleka.kinematics.inverse(0.32, 0.0)

    def step(self, fb):
        return [(-1.0, 1.0)[m] * -(20.0 * (fb.phi[m] - self.target[m]) + 0.4 * fb.phi_dot[m])
                / 0.08 for m in range(2)]


def test_a_python_controller_is_bound_at_the_start_recorded_and_refused_by_the_cli(cli, tmp_path):
    # The scenario's own `set` event is refused before anything runs, with its line, the
    # controller and the one way to drop it.
    with pytest.raises(ValueError) as e:
        baleka.run(JUMP, controller=JointPD())
    msg = str(e.value)
    for part in ("jump_table91.yaml:13: events.0.key", "Python controller 'JointPD'",
                 "controller.set_events: drop"):
        assert part in msg, msg
    res = baleka.run(baleka.load(JUMP, set={"controller.set_events": "drop",
                                            "duration_s": 1.0}), controller=JointPD())
    assert res.status == "done" and res.metrics.get("launches", 0) == 0
    written = res.write(tmp_path / "pd", plots=False)
    resolved = open(os.path.join(written, "scenario.resolved.yaml")).read()
    assert "python: JointPD" in resolved and "set_events: drop" in resolved
    p = run_cli(cli, "run", os.path.join(written, "scenario.resolved.yaml"), "--out",
                str(tmp_path / "again"))
    assert p.returncode == 2
    assert "controller.python" in p.stderr and "controller=JointPD()" in p.stderr, p.stderr
    assert not (tmp_path / "again").exists()
    # Python reruns it with the class, to the same trajectory.
    again = baleka.run(os.path.join(written, "scenario.resolved.yaml"), controller=JointPD())
    assert np.array_equal(again.trajectory["r"], res.trajectory["r"], equal_nan=True)
    # And without one it refuses as the command line does.
    with pytest.raises(ValueError, match="controller.python"):
        baleka.run(os.path.join(written, "scenario.resolved.yaml"))


def test_the_session_s_step_has_one_caller():
    calls = re.compile(r"(runner_?\s*(\.|->)|runner\(\)\s*\.)\s*(step|advance)\s*\(")
    found = []
    for top in ("src", "python/src", "bench"):
        for d, _, names in os.walk(os.path.join(SOURCE, top)):
            for n in names:
                if n.endswith((".cpp", ".hpp")):
                    path = os.path.join(d, n)
                    for k, line in enumerate(open(path), 1):
                        if calls.search(line):
                            found.append(f"{os.path.relpath(path, SOURCE)}:{k}")
    assert found and all(f.startswith("src/scenario/session.cpp:") for f in found), found
    assert len(found) == 2, found  # run_until's step, advance_to_control_request's advance
