"""HopperEnv against the contract gymnasium's environment checker checks, and its physics."""
import numpy as np
import pytest

import baleka
from conftest import scenario_path

JUMP = scenario_path("jump_table91.yaml")
HOLD = scenario_path("spring_damper_ks100.yaml")


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    seen = [obs]
    for a in actions:
        obs, *_ = env.step(a)
        seen.append(obs)
    return np.array(seen)


def test_spaces_reset_and_step_have_the_checked_types_shapes_and_bounds():
    env = baleka.HopperEnv(JUMP)
    obs_space, act_space = env.observation_space, env.action_space
    assert obs_space.shape == (10,) and obs_space.dtype == np.float64
    assert act_space.shape == (2,) and np.all(act_space.high == 58.0)
    assert len(env.observation_names) == 10 and env.observation_names[-1] == "phase"
    assert obs_space.high[-1] == 3  # four phases in table 9.1
    obs, info = env.reset(seed=3)
    assert isinstance(obs, np.ndarray) and obs.dtype == np.float64 and obs_space.contains(obs)
    assert isinstance(info, dict) and info["seed"] == 3
    for _ in range(20):
        out = env.step(act_space.sample(env.np_random))
        assert len(out) == 5
        obs, reward, terminated, truncated, info = out
        assert obs_space.contains(obs)
        assert isinstance(reward, float)
        assert isinstance(terminated, bool) and isinstance(truncated, bool)
        assert isinstance(info, dict)
    # One step is one control period.
    assert info["t"] == pytest.approx(20 * 0.005 + env._start["t"])


def test_the_observation_is_what_the_controller_sees_and_truth_is_in_info():
    env = baleka.HopperEnv(HOLD)
    obs, info = env.reset(seed=1)
    # The body is held 0.6 m up with the leg released at r = 0.43 m.
    assert obs[6] == pytest.approx(0.43, abs=0.005)
    assert info["true_r"] == pytest.approx(0.43, abs=0.005)
    assert info["body_z"] == pytest.approx(0.6, abs=1e-3)
    # phi from r, theta as the coaxial kinematics has it.
    r, theta = baleka.kinematics.forward(obs[0], obs[1])
    assert (r, theta) == pytest.approx((obs[6], obs[7]))


def test_the_same_seed_and_actions_give_the_same_episode():
    rng = np.random.default_rng(0)
    actions = rng.uniform(-20, 20, size=(60, 2))
    # Encoder noise makes the seed matter.
    s = baleka.load(JUMP, set={"drive.encoder_noise_counts": 2.0})
    a = rollout(baleka.HopperEnv(s), 5, actions)
    b = rollout(baleka.HopperEnv(s), 5, actions)
    c = rollout(baleka.HopperEnv(s), 6, actions)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # And reset() on the same env replays it too.
    env = baleka.HopperEnv(s)
    first = rollout(env, 5, actions)
    np.testing.assert_array_equal(first, rollout(env, 5, actions))


def test_currents_beyond_the_clamp_act_as_the_clamp():
    env = baleka.HopperEnv(HOLD)
    big = rollout(env, 1, [(500.0, -500.0)] * 30)
    clamped = rollout(env, 1, [(58.0, -58.0)] * 30)
    np.testing.assert_array_equal(big, clamped)


def test_virtual_model_actions_hold_the_leg_at_r_cmd():
    env = baleka.HopperEnv(HOLD, action="virtual_model")
    assert env.action_space.shape == (6,)

    def sag(ks):
        obs, _ = env.reset(seed=1)
        for _ in range(250):  # 1.25 s of a radial spring-damper on r_cmd 0.30 m, body held
            obs, *_ = env.step([0.30, 0.0, ks, 2 * (ks * 0.3) ** 0.5, 300.0, 10.0])
        return obs[6] - 0.30

    # The hanging leg's weight stretches the spring past r_cmd by (its weight) / ks: half the
    # sag at twice the stiffness, and a load that is part of the leg's 0.466 kg (4.6 N). (Stiffer
    # springs stop short in the joints' friction.)
    soft, stiff = sag(300.0), sag(600.0)
    assert 0 < stiff < soft < 0.02
    assert soft / stiff == pytest.approx(2.0, rel=0.15)
    assert 0.3 * 4.57 < soft * 300.0 < 4.57
    with pytest.raises(ValueError, match="6 values"):
        env.step([0.3, 0.0])


def test_the_time_limit_truncates_and_termination_needs_a_reset():
    env = baleka.HopperEnv(baleka.load(HOLD, set={"duration_s": 0.1}))
    env.reset(seed=0)
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, _ = env.step([0.0, 0.0])
        assert not terminated
        steps += 1
    assert 18 <= steps <= 21
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])
    # A termination rule of the caller's, then a reset starts a fresh episode.
    env = baleka.HopperEnv(HOLD, terminate=lambda obs, info: info["t"] >= 0.05)
    first, _ = env.reset(seed=0)
    for _ in range(100):
        *_, terminated, truncated, info = env.step([0.0, 0.0])
        if terminated:
            break
    assert terminated and not truncated and info["t"] == pytest.approx(0.05, abs=0.006)
    again, _ = env.reset(seed=0)
    np.testing.assert_array_equal(first, again)
    env.step([0.0, 0.0])


def test_a_jump_through_the_env_reaches_the_controller_s_height():
    # The scenario's own controller, driven from Python by its set-points per phase.
    env = baleka.HopperEnv(JUMP, action="virtual_model")
    obs, info = env.reset(seed=1)
    best, t = 0.0, 0.0
    while t < 1.2:
        launch = 0.6 <= t < 0.715
        action = ([0.40, 0.0, 1726.6, 0.0, 40.0, 0.5] if launch else
                  [0.25 if t < 0.6 else 0.30, 0.0, 632.8, 15.0, 40.0, 0.5])
        obs, reward, terminated, truncated, info = env.step(action)
        best = max(best, reward)
        t = info["t"]
    # The body rises well above its crouch: a jump of tens of centimetres.
    assert best > 0.15
