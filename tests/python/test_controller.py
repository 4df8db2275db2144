"""Controllers written in Python run through the emulated firmware exactly as C++ ones do."""
import numpy as np
import pytest

import baleka
from conftest import SOURCE, scenario_path
from python_joint_pd import JointPD
from python_jump import FIELDS, Jump


def max_difference(a, b):
    return max(float(np.nanmax(np.abs(a.trajectory[k] - b.trajectory[k])))
               for k in a.trajectory if k != "phase")


def test_python_pd_reproduces_the_cpp_joint_pd():
    s = baleka.load(f"{SOURCE}/examples/joint_pd.yaml")
    cpp = baleka.run(s)
    py = baleka.run(s, controller=JointPD(r=0.32, kp=20, kd=0.4))
    assert len(py.trajectory["t"]) == 200
    assert max_difference(py, cpp) <= 1e-9
    assert py.metrics == pytest.approx(cpp.metrics, abs=1e-9)
    # And it holds the leg where it was told to (the CSV's r is the firmware's measurement).
    assert py.trajectory["r"][-1] == pytest.approx(0.32, abs=0.01)


def test_python_table_91_jump_matches_the_cpp_controller():
    s = baleka.load(scenario_path("jump_table91.yaml"))
    cpp = baleka.run(s)
    py = baleka.run(s, controller=Jump())
    assert list(py.trajectory["phase"]) == list(cpp.trajectory["phase"])
    assert max_difference(py, cpp) <= 1e-9
    assert py.metrics["apex_height_m"] == pytest.approx(0.40321, rel=0.05)  # the thesis's


class Recorder(baleka.Controller):
    """Holds zero current and records what it was given."""

    def __init__(self):
        super().__init__()
        self.seen = []

    def step(self, fb):
        self.seen.append((fb.cycle, fb.t, fb.counts, fb.phi, fb.current_dc1, fb.current))
        return (0.0, 0.0)


def test_feedback_is_the_decoded_bus_in_raw_units_and_si():
    s = baleka.load(scenario_path("spring_damper_ks100.yaml"), set={"duration_s": 0.1})
    rec = Recorder()
    baleka.run(s, controller=rec)
    # 200 Hz for 0.1 s; the first cycle's replies arrive in the second period.
    assert 18 <= len(rec.seen) <= 20
    cycles = [c for c, *_ in rec.seen]
    assert cycles == list(range(cycles[0], cycles[0] + len(cycles)))
    cycle, t, counts, phi, dc1, amps = rec.seen[-1]
    assert t == pytest.approx(cycle * 0.005)
    # 2000 counts a revolution, zero at phi = pi; motor 1 counts up as phi1 decreases.
    assert phi[0] == pytest.approx(np.pi - counts[0] * 2 * np.pi / 2000)
    assert phi[1] == pytest.approx(np.pi + counts[1] * 2 * np.pi / 2000)
    assert amps[0] == pytest.approx(dc1[0] * 60 / 8192)


def test_a_python_exception_stops_the_run_and_propagates():
    class Broken(baleka.Controller):
        def step(self, fb):
            if fb.cycle > 5:
                raise ZeroDivisionError("controller bug")
            return (0.0, 0.0)

    with pytest.raises(ZeroDivisionError, match="controller bug"):
        baleka.run(scenario_path("spring_damper_ks100.yaml"), controller=Broken())


@pytest.mark.parametrize("value, error", [((1.0,), TypeError), ("ab", TypeError),
                                          ((float("nan"), 0.0), ValueError)])
def test_a_bad_return_value_is_a_clear_error(value, error):
    class Bad(baleka.Controller):
        def step(self, fb):
            return value

    with pytest.raises(error, match="Controller.step"):
        baleka.run(scenario_path("spring_damper_ks100.yaml"), controller=Bad())


def test_not_a_controller_is_refused():
    with pytest.raises(TypeError, match="baleka.Controller"):
        baleka.run(scenario_path("spring_damper_ks100.yaml"), controller=object())


def test_currents_beyond_the_drive_limit_saturate_without_a_crash():
    class Slam(baleka.Controller):
        def step(self, fb):
            return (1e6, -1e6)

    res = baleka.run(baleka.load(scenario_path("spring_damper_ks100.yaml"),
                                 set={"duration_s": 0.3}), controller=Slam())
    # The drive's current loop limits what flows to its 60 A peak.
    assert res.metrics["max_current_a"] <= 60.0 + 1e-6


class Renamed(Jump):
    """Table 9.1's jump under phase names of its own."""
    phases = ["settle", "thrust", "flight", "recover"]
    settings = [f"phases.{p}.{f}" for p in phases for f in FIELDS]


def test_a_controller_s_own_phase_names_are_what_metrics_and_events_match(cli, tmp_path):
    s = baleka.load(scenario_path("jump_table91.yaml"))
    cpp = baleka.run(s)
    # The scenario's `controller.phases.*` event reaches every phase of the controller; the
    # launches are counted in its own launch phase, found by name (thrust), not by index.
    py = baleka.run(s, controller=Renamed())
    assert cpp.metrics["launches"] == py.metrics["launches"] == 1
    assert py.metrics["launch_duration_s"] == pytest.approx(cpp.metrics["launch_duration_s"],
                                                            abs=1e-9)
    assert py.hops[0]["t_launch_s"] == cpp.hops[0]["t_launch_s"] > 0.6
    assert set(py.trajectory["phase"]) == {"-", "settle", "thrust", "flight", "recover"}
    # Named in the scenario, the controller's phases are taken by the run that has them...
    named = baleka.load(scenario_path("jump_table91.yaml"),
                        set={"metrics.launch_phases": "[thrust]",
                             "metrics.flight_phases": "[flight]"})
    assert baleka.run(named, controller=Renamed()).metrics["launches"] == 1
    # ... and refused, listing the phases, by a run whose controller has no such phase.
    with pytest.raises(ValueError, match=r"no phase named 'thrust'.*0 stance, 1 launch"):
        baleka.run(named)
    with pytest.raises(ValueError, match=r"no phase named 'launch'.*0 settle, 1 thrust"):
        baleka.run(baleka.load(scenario_path("jump_table91.yaml"),
                               set={"metrics.launch_phases": "[launch]"}), controller=Renamed())
    # A gain set by phase name, from Python, reaches that phase only.
    sim = baleka.Simulator(s, controller=Renamed())
    sim.set("controller.phases.thrust.radial.ks", 1500.0)
    with pytest.raises(ValueError, match=r"no phase 'launch' \(the phases: 0 settle, 1 thrust"):
        sim.set("controller.phases.launch.radial.ks", 1500.0)
