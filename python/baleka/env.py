"""HopperEnv: the simulated leg as a Gymnasium-style environment (no gymnasium needed).

One step is one control period. The policy's action is commanded in the period whose decoded
feedback it was given, through the emulated firmware and bus, as a controller's output is.
"""

import numpy as np

from . import _core


class Box:
    """A box in R^n: low and high (inclusive; +-inf where unbounded), shape and dtype."""

    def __init__(self, low, high, dtype=np.float64):
        self.low = np.asarray(low, dtype=dtype)
        self.high = np.asarray(high, dtype=dtype)
        self.shape = self.low.shape
        self.dtype = np.dtype(dtype)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    def sample(self, rng=None):
        rng = rng if rng is not None else np.random.default_rng()
        lo = np.where(np.isfinite(self.low), self.low, -1.0)
        hi = np.where(np.isfinite(self.high), self.high, 1.0)
        return rng.uniform(lo, hi).astype(self.dtype)

    def __repr__(self):
        return f"Box({self.low}, {self.high}, {self.shape}, {self.dtype})"


OBSERVATION = ("phi1", "phi2", "dphi1", "dphi2", "i1", "i2", "r", "theta", "r_dot", "phase")
ACTIONS = {
    "currents": ("i1", "i2"),
    "virtual_model": ("r_cmd", "s_cmd", "radial_ks", "radial_kd", "tangential_ks",
                      "tangential_kd"),
}


def height_gain(obs, info, start):
    """The default reward: the body's height above where the episode started (m)."""
    return info["body_z"] - start["body_z"]


def body_on_floor(obs, info):
    """The default end of an episode: the body itself touches the floor."""
    return info["body_floor_fz"] > 0.0


class HopperEnv:
    """HopperEnv(scenario, action="currents", reward=None, terminate=None).

    scenario: a baleka.Scenario or a path; its duration is the episode's time limit
    (truncated), its controller's phase table gives the observation's phase.
    observation (float64): both motor angles (rad), their rates (rad/s), the measured currents
    (A), r (m), theta (rad), r_dot (m/s) and the phase index: what the controller sees, decoded
    from the bus. Ground truth is only in `info`.
    action "currents": the two current commands (A), clamped as the firmware clamps (+-58 A).
    action "virtual_model": r_cmd (m), s_cmd (m) and the radial and tangential ks (N/m) and kd
    (N s/m) of the virtual model, which turns them into currents.
    An action outside action_space is clipped to it: info["action_clipped"] is then True and
    info["action"] holds what was commanded. A value that is not a finite number raises
    ValueError.
    reward(obs, info, start) -> float (default: height_gain); terminate(obs, info) -> bool
    (default: body_on_floor); a simulation that fails also terminates.
    reset(seed) seeds the run (its sensor noise and bus faults): the same seed and actions give
    the same episode; reset() without a seed takes the next seed after the last.
    """

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, scenario, action="currents", reward=None, terminate=None):
        from . import _scenario
        self.scenario = _scenario(scenario)
        self.action_mode = action
        self._core = _core._EnvCore(self.scenario, action)
        self.observation_space = Box(*self._core.observation_bounds())
        self.action_space = Box(*self._core.action_bounds())
        self.observation_names = OBSERVATION
        self.action_names = ACTIONS[action]
        self._reward = reward or height_gain
        self._terminate = terminate or body_on_floor
        self._seed = None
        self._over = True
        self.np_random = np.random.default_rng()

    def reset(self, seed=None, options=None):
        if seed is not None:
            self._seed = int(seed)
            self.np_random = np.random.default_rng(self._seed)
        elif self._seed is None:
            self._seed = int(self.scenario.keys["seed"])
        else:
            self._seed += 1
        obs, info, finished, error = self._core.reset(self._seed)
        if finished:
            raise RuntimeError(f"HopperEnv: the run ended before its first control period: {error}")
        self._start = dict(info)
        self._over = False
        info["seed"] = self._seed
        return obs, info

    def step(self, action):
        if self._over:
            raise RuntimeError("HopperEnv: the episode is over: call reset()")
        obs, info, finished, error = self._core.step(np.asarray(action, dtype=np.float64))
        failed = bool(error)
        if failed:
            info["error"] = error
        terminated = failed or bool(self._terminate(obs, info))
        truncated = bool(finished) and not terminated
        self._over = terminated or truncated
        reward = float(self._reward(obs, info, self._start))
        return obs, reward, terminated, truncated, info

    def close(self):
        self._core = _core._EnvCore(self.scenario, self.action_mode)
        self._over = True
