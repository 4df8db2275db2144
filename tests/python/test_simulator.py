"""Simulator: stepping from Python, live ground truth, and events at any time."""
import numpy as np
import pytest

import baleka
from conftest import scenario_path

JUMP = scenario_path("jump_table91.yaml")


def test_stepping_to_the_end_gives_run_s_result():
    s = baleka.load(scenario_path("spring_damper_ks100.yaml"))
    sim = baleka.Simulator(s)
    sim.run_until(0.5)
    assert sim.time == pytest.approx(0.5)
    for _ in range(10):
        sim.step(7)
    sim.run_until(s.duration)
    assert sim.done
    whole = baleka.run(s)
    part = sim.result()
    for k in whole.trajectory:
        np.testing.assert_array_equal(part.trajectory[k], whole.trajectory[k])
    assert part.metrics == whole.metrics


def test_state_is_a_live_read_only_view_of_the_ground_truth():
    sim = baleka.Simulator(baleka.load(JUMP))
    state, phi = sim.state, sim.phi
    z0 = float(state["body_z"])
    sim.run_until(0.3)
    # The leg crouches from 0.217 m towards 0.25 m in stance: the body rises, and the views see it.
    assert float(state["body_z"]) == sim.body_z != z0
    assert phi[0] == sim.state["phi1"] and phi.shape == (2,)
    assert float(state["t"]) == pytest.approx(0.3)
    with pytest.raises(ValueError):
        phi[0] = 1.0
    # Standing: the floor carries the weight (2.2 kg) within a few percent.
    assert sim.grf_z == pytest.approx(2.2 * 9.81, rel=0.1)
    # r is the true leg length: the hip-to-foot distance.
    assert sim.r == pytest.approx(np.hypot(state["foot_x"], state["foot_z"]))


def without_trigger(tmp_path):
    text = open(JUMP).read().replace("  - {t_s: 0.6, type: trigger}\n", "")
    assert text != open(JUMP).read()
    path = tmp_path / "stand.yaml"
    path.write_text(text)
    return path


def test_a_trigger_from_python_equals_the_scenario_s_trigger_event(tmp_path):
    sim = baleka.Simulator(baleka.load(without_trigger(tmp_path), set={"duration_s": 1.5}))
    sim.run_until(0.6)
    sim.trigger()
    sim.run_until(1.5)
    scripted = baleka.run(baleka.load(JUMP, set={"duration_s": 1.5}))
    by_hand = sim.result()
    np.testing.assert_array_equal(by_hand.trajectory["body_z"], scripted.trajectory["body_z"])
    assert by_hand.metrics["apex_height_m"] == scripted.metrics["apex_height_m"] > 0.3


def test_a_push_and_a_set_change_the_run(tmp_path):
    stand = baleka.load(without_trigger(tmp_path), set={"duration_s": 2.5})

    def settle(act):
        sim = baleka.Simulator(stand)
        sim.run_until(0.2)
        act(sim)
        sim.run_until(2.5)
        return sim.result().trajectory["r"][-1]

    # A stance set-point 5 cm longer moves where the leg settles by about 5 cm, and the spring
    # sits below its set-point by the weight it carries over its stiffness: more than the
    # body's (1.734 kg), less than the whole robot's (2.2 kg).
    r_calm = settle(lambda sim: None)
    r_moved = settle(lambda sim: sim.set("stance.r_cmd", 0.30))
    assert r_moved - r_calm == pytest.approx(0.05, abs=0.01)
    assert 1.734 * 9.81 / 632.8 < 0.25 - r_calm < 2.2 * 9.81 / 632.8
    # 40 N down for 0.1 s compresses the stance spring further (by about 40 / 632.8 = 6 cm).
    calm, pushed = baleka.Simulator(stand), baleka.Simulator(stand)
    for sim in (calm, pushed):
        sim.run_until(1.5)
    pushed.push(-40.0, 0.1)
    calm.run_until(1.6)
    pushed.run_until(1.6)
    assert calm.r - pushed.r == pytest.approx(40 / 632.8, rel=0.5)
    bad = baleka.Simulator(stand)
    with pytest.raises(ValueError, match="no.such.key"):
        bad.set("no.such.key", 1.0)


def test_a_python_controller_in_the_simulator():
    class Zero(baleka.Controller):
        calls = 0

        def step(self, fb):
            Zero.calls += 1
            return (0.0, 0.0)

    sim = baleka.Simulator(baleka.load(scenario_path("spring_damper_ks100.yaml")), controller=Zero())
    sim.run_until(0.1)
    assert 18 <= Zero.calls <= 20
