"""The Gymnasium environments: check_env, seeding, rendering, the goal-conditioned
reward, the back-step map, and the native vector environment's equality with B single
environments, bit for bit."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import snakec
from snakec.envs import navigation as nav
from conftest import DESIGNS

FAST = dict(elements=32, steps_per_period=20)  # a coarse simulator keeps the tests quick


@pytest.mark.parametrize("env_id", ["snakec/Navigation-v0", "snakec/NavigationGoal-v0"])
def test_check_env(env_id):
    env = gym.make(env_id, render_mode="rgb_array", **FAST)
    check_env(env.unwrapped, skip_render_check=False)


def test_defaults_are_section_4_2_3():
    env = gym.make("snakec/Navigation-v0").unwrapped
    assert env.max_bias == pytest.approx(276e3)  # b_m = p_m = 276 kPa
    assert env.period == 1.0
    obs, info = env.reset(seed=0)
    np.testing.assert_array_equal(info["target"], [0.0, 0.5])  # the fixed target of Fig 4.5B
    np.testing.assert_allclose(obs[:3], [0.0, 0.5, np.pi / 2], atol=1e-12)
    assert np.all(obs[3:] == 0.0)  # zero action history
    assert env._env.resolution() == (125, 60)  # the design's [simulation] (with restart_steps = 3)


def test_seeding_is_reproducible_and_targets_lie_in_the_half_ring():
    env = gym.make("snakec/Navigation-v0", target="random", **FAST)
    a = [env.reset(seed=7)[1]["target"] for _ in range(1)]
    b = [env.reset(seed=7)[1]["target"] for _ in range(1)]
    np.testing.assert_array_equal(a, b)
    targets = np.array([env.reset(seed=s)[1]["target"] for s in range(300)])
    d = np.hypot(targets[:, 0], targets[:, 1])
    alpha = np.arctan2(targets[:, 1], targets[:, 0])
    assert d.min() >= 0.3 - 1e-12 and d.max() <= 1.0 + 1e-12
    assert alpha.min() >= -1e-12 and alpha.max() <= np.pi + 1e-12
    # Spread over the ring, not stuck at a point.
    assert d.max() - d.min() > 0.5 and alpha.max() - alpha.min() > 2.5
    # Same seed, same actions, same trajectory.
    runs = []
    for _ in range(2):
        env.reset(seed=3)
        rng = np.random.default_rng(0)
        runs.append([env.step(rng.uniform(-1, 1, 3))[0] for _ in range(5)])
    np.testing.assert_array_equal(runs[0], runs[1])


def test_reward_follows_eq_4_13_and_the_episode_ends_in_150_s():
    env = gym.make("snakec/Navigation-v0", **FAST).unwrapped
    obs, _ = env.reset(seed=0)
    obs, r, term, trunc, info = env.step([0.0, 0.0, 1.0])
    dl = info["distance"]
    d = abs(obs[2])
    dr = d if d <= np.pi / 2 else np.pi - d
    assert r == pytest.approx(-0.15 * dl / 0.5 - 1.0 * 2 * dr / np.pi, abs=1e-12)
    steps = 1
    while not (term or trunc):
        obs, r, term, trunc, info = env.step([0.0, 0.0, 1.0])
        steps += 1
    assert trunc and not term and steps == 150 and info["time"] == pytest.approx(150.0)


def test_success_gives_r_g_and_terminates():
    env = gym.make("snakec/Navigation-v0", target=(0.02, 0.0), target_radius=0.05, **FAST).unwrapped
    env.reset(seed=0)
    obs, r, term, trunc, info = env.step([0.0, 0.0, 1.0])
    assert term and not trunc and info["success"]
    assert info["time"] < 1.0  # it stops where it arrives, within the period
    # R_g = 50 plus the shaping terms: w1·ΔL/ΔL0 ≥ -0.15·0.05/0.02, w2·2Δθr/π ≥ -1.
    assert r >= 50.0 - 0.15 * 0.05 / 0.02 - 1.0


def test_goal_env_compute_reward_recomputes_the_step_reward():
    env = gym.make("snakec/NavigationGoal-v0", **FAST).unwrapped
    obs, _ = env.reset(seed=5)
    assert set(obs) == {"observation", "achieved_goal", "desired_goal"}
    rng = np.random.default_rng(1)
    for _ in range(6):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, 3))
        again = env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info)
        assert again == pytest.approx(r, abs=1e-9)
    # Batched, with another goal: the relabelled reward of HER.
    goals = np.stack([obs["desired_goal"], obs["achieved_goal"]])
    ach = np.stack([obs["achieved_goal"]] * 2)
    rr = env.compute_reward(ach, goals, np.array([info, info]))
    assert rr.shape == (2,) and rr[0] == pytest.approx(r, abs=1e-9)
    assert rr[1] >= 50.0 - 1.0  # the achieved goal itself is within ε


def test_back_step_flips_c_only():
    a = np.array([0.3, -0.7, 0.2])
    np.testing.assert_array_equal(nav.back_step(a), [0.3, -0.7, -1.0])
    np.testing.assert_array_equal(nav.back_step(nav.back_step(a))[:2], a[:2])
    assert nav.back_step([0.0, 0.0, -0.5])[2] == 1.0
    # c = 0 plays +1, so its back step is -1.
    assert nav.back_step([0.0, 0.0, 0.0])[2] == -1.0


def test_back_stepping_approximately_retraces_the_path():
    """§4.2.3: with f(a) = (b_a1, b_a2, -c) the motion is approximately reversible:
    playing the reversed actions brings the robot back much closer to the start than
    it went."""
    env = gym.make("snakec/Navigation-v0", target=(5.0, 5.0), **FAST).unwrapped
    env.reset(seed=0)
    acts = [np.array([0.2, 0.0, 1.0])] * 8
    for a in acts:
        env.step(a)
    out = np.hypot(*env._env.pose()[:2])
    for a in reversed(acts):
        env.step(nav.back_step(a))
    back = np.hypot(*env._env.pose()[:2])
    assert out > 0.05 and back < 0.5 * out


def test_render_draws_the_body():
    env = gym.make("snakec/Navigation-v0", render_mode="rgb_array", render_size=(200, 160), **FAST)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (160, 200, 3) and frame.dtype == np.uint8
    green = (frame[..., 1] > 90) & (frame[..., 0] < 60)  # the body's colour
    red = (frame[..., 0] > 180) & (frame[..., 1] < 60)  # the target
    assert green.sum() > 100 and red.sum() > 5
    env.step([1.0, 0.0, 1.0])
    assert not np.array_equal(env.render(), frame)


def test_non_navigation_designs_are_refused_with_the_reason():
    with pytest.raises(ValueError, match="planar"):
        nav.NavigationEnv(DESIGNS / "spiral6.toml")
    with pytest.raises(ValueError, match="sinusoid"):
        nav.NavigationEnv(DESIGNS / "snake6.toml")
    with pytest.raises(snakec.DesignError):
        nav.NavigationEnv(overrides={"waveform.period": "-1 s"})


@pytest.mark.parametrize("target", ["fixed", "random"])
def test_vector_env_equals_single_envs_bit_for_bit(target):
    B, steps = 6, 40
    # Short episodes so that autoreset happens several times within the run.
    kw = dict(target=target, time_limit=7.0, **FAST)
    venv = gym.make_vec("snakec/Navigation-v0", num_envs=B, vectorization_mode="vector_entry_point", **kw)
    assert isinstance(venv.unwrapped, nav.NavigationVectorEnv)
    sync = gym.vector.SyncVectorEnv([lambda: gym.make("snakec/Navigation-v0", **kw) for _ in range(B)])
    o1, _ = venv.reset(seed=11)
    o2, _ = sync.reset(seed=11)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(2)
    resets = 0
    for _ in range(steps):
        a = rng.uniform(-1, 1, (B, 3))
        r1 = venv.step(a)
        r2 = sync.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            np.testing.assert_array_equal(x, y)
        resets += int(np.sum(r1[2] | r1[3]))
    assert resets >= B  # every environment reset at least once


def test_vector_env_renders_each_env():
    venv = nav.NavigationVectorEnv(3, render_mode="rgb_array", render_size=(64, 64), **FAST)
    venv.reset(seed=0)
    frames = venv.render()
    assert len(frames) == 3 and all(f.shape == (64, 64, 3) for f in frames)


def test_arm_reach_check_env():
    check_env(gym.make("snakec/ArmReach-v0", render_mode="rgb_array").unwrapped, skip_render_check=False)


def test_arm_reach_driven_to_a_poses_own_contractions_reaches_it():
    """Walking the contractions to those the statics gives for a pose puts the tip on
    that pose's forward kinematics: the inverse statics and the FK agree end to end."""
    env = gym.make("snakec/ArmReach-v0").unwrapped
    bends = [(0.6, 0.4), (0.9, 2.5)]
    goal = np.array(env._env.tip_of(bends))
    want = np.array(env._env.contractions_of(bends))
    obs, _ = env.reset(seed=0, options={"goal": goal})
    np.testing.assert_allclose(obs["achieved_goal"], [0, 0, 0.22], atol=1e-12)  # straight: 2 × (100 + 2 × 5) mm
    success = False
    for _ in range(50):
        step = np.clip((want - env._env.contractions()) / 1e-3, -1, 1)
        obs, r, term, trunc, info = env.step(step)
        success = info["is_success"]
        if np.allclose(env._env.contractions(), want, atol=1e-12):
            break
    assert success and r == 0.0
    np.testing.assert_allclose(obs["achieved_goal"], goal, atol=1e-7)
    assert info["misfit"] < 1e-9
    assert env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info) == r


def test_arm_reach_rewards_and_seeding():
    env = gym.make("snakec/ArmReach-v0", reward_type="dense").unwrapped
    o1, _ = env.reset(seed=4)
    o2, _ = env.reset(seed=4)
    np.testing.assert_array_equal(o1["desired_goal"], o2["desired_goal"])
    obs, r, *_ , info = env.step(np.full(6, 0.5))
    assert r == pytest.approx(-np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]), abs=1e-12)
    # Relabelled goals, batched.
    g = np.stack([obs["achieved_goal"], obs["desired_goal"]])
    rr = env.compute_reward(np.stack([obs["achieved_goal"]] * 2), g, [info, info])
    assert rr[0] == 0.0 and rr[1] == pytest.approx(r)
    # Pulling one cable against the others is met by the nearest pose, with its misfit.
    env.reset(seed=0)
    for _ in range(10):
        *_, info = env.step(np.array([1.0, 0, 0, 0, 0, 0]))
    assert info["misfit"] > 1e-4


def test_arm_reach_refuses_other_families():
    with pytest.raises(ValueError, match="arm design"):
        gym.make("snakec/ArmReach-v0", design=DESIGNS / "snake6.toml")
