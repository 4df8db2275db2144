#!/usr/bin/python3
"""A joint-space PD controller in Python, run through the emulated firmware and bus.

The twin of examples/joint_pd_controller.cpp: it holds both motors at the angles of a leg
pose. Run it with PYTHONPATH=build/python /usr/bin/python3 examples/python_joint_pd.py
"""
import math
import os
import sys

import baleka
from baleka import kinematics


class JointPD(baleka.Controller):
    def __init__(self, r=0.3, theta=0.0, kp=20.0, kd=0.5, clamp=58.0):
        super().__init__()
        self.kp, self.kd, self.clamp = kp, kd, clamp
        self.target = kinematics.inverse(r, theta)
        self.r_cmd = kinematics.forward(*self.target)[0]

    def step(self, fb):
        tau = [-(self.kp * (fb.phi[m] - self.target[m]) + self.kd * fb.phi_dot[m]) for m in range(2)]
        # The drives' signs and the torque constant the controller assumes, as in C++.
        currents = baleka.drive.currents_for_torques(tau)
        self.diag.r_cmd = self.r_cmd
        return [min(max(i, -self.clamp), self.clamp) for i in currents]


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    scenario = baleka.load(os.path.join(here, "joint_pd.yaml"))
    res = baleka.run(scenario, controller=JointPD(r=0.32, kp=20, kd=0.4))
    r = res.trajectory["r"]
    print(f"r at the end: {r[-1]:.4f} m (held at 0.32 m)")
    sys.exit(0 if abs(r[-1] - 0.32) < 0.01 else 1)
