#!/usr/bin/python3
"""Table 9.1's jump, with the phase machine and the virtual model written in Python.

The four phases (stance, launch, flight, landing) and their guards are the thesis's; the law
is the final firmware's (its arc rate carries an extra factor r). Run it against the C++
controller with PYTHONPATH=build/python /usr/bin/python3 examples/python_jump.py
"""
import os
import sys

import baleka
from baleka import kinematics

CLAMP, R_MIN, R_MAX = 58.0, 0.15, 0.45


def gains(ks_r, kd_r, ks_s, kd_s, r_cmd):
    return {"radial": {"ks": ks_r, "kd": kd_r, "scale": 1.0},
            "tangential": {"ks": ks_s, "kd": kd_s, "scale": 1.0}, "r_cmd": r_cmd, "s_cmd": 0.0}


FIELDS = ("radial.ks", "radial.kd", "radial.scale", "tangential.ks", "tangential.kd",
          "tangential.scale", "r_cmd", "s_cmd")


class Jump(baleka.Controller):
    phases = ["stance", "launch", "flight", "landing"]
    # What a scenario's `set` events may change: controller.phases.<phase>.<field> reaches
    # "phases.<phase>.<field>" (the range: any finite value).
    settings = [f"phases.{p}.{f}" for p in phases for f in FIELDS]

    def __init__(self):
        super().__init__()
        self.table = [gains(632.8, 15, 400, 5, 0.25), gains(1726.6, 0, 400, 5, 0.40),
                      gains(632.8, 15, 400, 5, 0.30), gains(632.8, 15, 400, 5, 0.30)]
        self.reset()

    def reset(self):
        self.phase, self.cycles, self.armed, self.prev_trigger = 0, 0, False, False

    def set(self, name, value):
        # One of self.settings: "phases.<phase>.<field>".
        _, phase, *field = name.split(".")
        g = self.table[self.phases.index(phase)]
        if len(field) == 1:
            g[field[0]] = value
        else:
            g[field[0]][field[1]] = value
        return True

    def transition(self, r, r_dot, dt):
        self.cycles += 1
        t_in = self.cycles * dt + 1e-12
        if self.phase == 0 and self.armed and t_in >= 0.5:
            self.armed, nxt = False, 1
        elif self.phase == 1 and r >= 0.38:
            nxt = 2
        elif self.phase == 2 and t_in >= 0.08 and r_dot <= -0.5:
            nxt = 3
        elif self.phase == 3 and t_in >= 1.0:
            nxt = 0
        else:
            return
        self.phase, self.cycles = nxt, 0

    def step(self, fb):
        if fb.trigger and not self.prev_trigger:
            self.armed = True
        self.prev_trigger = fb.trigger
        J = kinematics.jacobian(fb.phi1, fb.phi2)
        a, r, th = J[0][0], fb.r, fb.theta
        r_dot = a * (fb.dphi1 + fb.dphi2)
        self.transition(r, r_dot, fb.dt)
        g = self.table[self.phase]
        r_cmd = min(max(g["r_cmd"], R_MIN), R_MAX)
        s_dot_true = r_dot * th + r * 0.5 * (fb.dphi1 - fb.dphi2)
        s_dot = r_dot * th + r * s_dot_true  # the firmware's arc rate
        f_r = g["radial"]["ks"] * (r - r_cmd) + g["radial"]["kd"] * r_dot
        f_s = g["tangential"]["ks"] * (r * th - g["s_cmd"]) + g["tangential"]["kd"] * s_dot
        F0, F1 = g["radial"]["scale"] * f_r, g["tangential"]["scale"] * f_s
        tau = (a * F0 + (a * th + 0.5 * r) * F1, a * F0 + (a * th - 0.5 * r) * F1)
        d = self.diag
        d.phase, d.r_cmd, d.s_cmd, d.f_r, d.f_s = self.phase, r_cmd, g["s_cmd"], F0, F1
        d.tau1, d.tau2 = tau
        # tau is what the leg exerts: the drives turn against it (I = -sign tau / Kt).
        currents = baleka.drive.currents_for_torques((-tau[0], -tau[1]))
        return [min(max(i, -CLAMP), CLAMP) for i in currents]


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    scenario = baleka.load(os.path.join(here, "..", "scenarios", "jump_table91.yaml"))
    python = baleka.run(scenario, controller=Jump())
    cpp = baleka.run(scenario)
    print(f"apex: Python {python.metrics['apex_height_m']:.4f} m, "
          f"C++ {cpp.metrics['apex_height_m']:.4f} m")
    sys.exit(0 if abs(python.metrics["apex_height_m"] - cpp.metrics["apex_height_m"]) < 1e-3 else 1)
