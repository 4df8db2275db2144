"""baleka from Python: the Baleka hopping leg simulated with MuJoCo, its drives, bus and firmware.

    import baleka
    res = baleka.run("scenarios/jump_table91.yaml")
    print(res.metrics["apex_height_m"])

load() reads a scenario (with keys set by name), run() runs it to a Result, run_many() runs
many on the worker pool, Simulator steps one from Python, Controller is the base of a
controller written in Python, HopperEnv is a Gymnasium-style environment, kinematics holds
the leg's forward and inverse kinematics, drive the drives' signs, torque constant and the
torque-current conversions, metric_names() every metric a run reports, and pclink speaks the
robot's PC link (to `baleka serve` or the robot itself).
"""

import os as _os

from . import _core
from ._core import (Controller, Diagnostics, Feedback, Result, Scenario, ScenarioError,
                    Simulator, drive, kinematics, metric_names)
from . import pclink
from .env import Box, HopperEnv

__version__ = _core.__version__
__all__ = ["load", "run", "run_many", "Scenario", "Result", "Simulator", "Controller",
           "Feedback", "Diagnostics", "ScenarioError", "SimulationError", "HopperEnv", "Box",
           "kinematics", "drive", "metric_names", "pclink"]


class SimulationError(RuntimeError):
    """The simulation failed (it became unstable): `.result` holds the run up to then."""

    def __init__(self, result):
        super().__init__(result.error)
        self.result = result


def _yaml_text(value, inner=False):
    # A Python value as the YAML text `--set` takes: floats in their shortest exact form, lists
    # and dicts in YAML's flow style (`events=[]`, `metrics.launch_phases=[thrust]`), None as ~.
    import json
    import numpy as np
    if value is None:
        return "~"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, str):
        return json.dumps(value) if inner else value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_text(v, True) for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{_yaml_text(str(k), True)}: {_yaml_text(v, True)}"
                               for k, v in value.items()) + "}"
    raise TypeError(f"set: {value!r} is not a number, a bool, a string, a list, a dict or None")


def load(path, set=None):
    """Load a scenario file; `set` maps dotted keys to values, as `--set KEY=VALUE` does.

    Invalid input raises ScenarioError (a ValueError) whose text is `file:line: key: ...`.
    """
    sets = [f"{k}={_yaml_text(v)}" for k, v in (set or {}).items()]
    return _core._load(_os.fspath(path), sets)


def _scenario(s):
    return s if isinstance(s, Scenario) else load(s)


def run(scenario, out=None, controller=None, capture=False):
    """Run a scenario (a Scenario or a path) to its end and return its Result.

    controller: a baleka.Controller to run in place of the scenario's own. capture: keep the
    bus frames (Result.bus). out: also write the run's files there, as `baleka run --out` does.
    A simulation that fails raises SimulationError; a Python controller's exception propagates.
    """
    res = _core._run(_scenario(scenario), controller, capture)
    if res.status == "simulation_failed":
        raise SimulationError(res)
    if out is not None:
        res.write(_os.fspath(out))
    return res


def run_many(scenarios, jobs=0, controllers=None, capture=False):
    """Run many scenarios and return their Results in order.

    Runs with the scenarios' own (C++) controllers run on the library's worker pool (`jobs`
    threads; 0: every core) without the GIL. A run with a Python controller needs the GIL for
    every control period, so those run one after another in the calling thread, after the
    pool's. Either way each result equals run() of the same scenario.
    """
    scs = [_scenario(s) for s in scenarios]
    ctls = list(controllers) if controllers is not None else [None] * len(scs)
    if len(ctls) != len(scs):
        raise ValueError(f"run_many: {len(ctls)} controllers for {len(scs)} scenarios")
    pooled = [i for i, c in enumerate(ctls) if c is None]
    results = [None] * len(scs)
    for i, r in zip(pooled, _core._run_many([scs[i] for i in pooled], jobs, capture)):
        results[i] = r
    for i, c in enumerate(ctls):
        if c is not None:
            results[i] = _core._run(scs[i], c, capture)
    for r in results:
        if r.status == "simulation_failed":
            raise SimulationError(r)
    return results
