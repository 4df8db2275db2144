"""run_many: the pool's results equal the serial runs, Python controllers included."""
import numpy as np
import pytest

import baleka
from conftest import SOURCE, scenario_path
from python_joint_pd import JointPD


def scenarios():
    return [baleka.load(scenario_path("drop_ks632_kd15.yaml"),
                        set={"duration_s": 0.6, "initial.foot_clearance_m": h})
            for h in (0.02, 0.05, 0.08, 0.11)]


def same(a, b):
    assert a.metrics == b.metrics
    for k in a.trajectory:
        np.testing.assert_array_equal(a.trajectory[k], b.trajectory[k])


def test_run_many_equals_the_runs_one_by_one():
    scs = scenarios()
    pooled = baleka.run_many(scs, jobs=2)
    assert [r.scenario.keys["initial.foot_clearance_m"] for r in pooled] == [0.02, 0.05, 0.08,
                                                                              0.11]
    for s, r in zip(scs, pooled):
        same(r, baleka.run(s))
    # Higher drops land harder.
    peaks = [r.metrics["peak_grf_n"] for r in pooled]
    assert peaks == sorted(peaks)


def test_python_controllers_run_serially_in_order_with_the_rest():
    pd = baleka.load(f"{SOURCE}/examples/joint_pd.yaml", set={"duration_s": 0.3})
    scs = scenarios()[:2] + [pd, pd]
    ctls = [None, None, JointPD(r=0.32, kp=20, kd=0.4), JointPD(r=0.30, kp=20, kd=0.4)]
    out = baleka.run_many(scs, jobs=2, controllers=ctls)
    same(out[0], baleka.run(scs[0]))
    same(out[2], baleka.run(pd, controller=JointPD(r=0.32, kp=20, kd=0.4)))
    same(out[3], baleka.run(pd, controller=JointPD(r=0.30, kp=20, kd=0.4)))
    with pytest.raises(ValueError, match="controllers"):
        baleka.run_many(scs, controllers=ctls[:2])
