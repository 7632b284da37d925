"""Chapter 4's locomotion and navigation task (§4.2.2–4.2.3) as Gymnasium environments.

The robot is a planar design (default: ``designs/nav2023.toml``, the §4.2.3 snake) run
by snakec's serpentine simulator in Rust; one step is one actuation period T.

- **Action** (eq 4.10), in [-1, 1]³: b_a1 = b_m·a₀, b_a2 = b_m·a₁, and the wave
  direction c = +1 for a₂ ≥ 0, else -1. The four path biases follow eq 4.11 and ramp
  from the previous period's (eq 4.9).
- **Observation** (eq 4.12): (ΔX, ΔY, Δθ, b_a1 of the last two steps, b_a2 of the
  last two), positions in m, Δθ in (-π, π], biases as fractions of b_m.
- **Reward** (eq 4.13–4.14): w₁·ΔL/ΔL₀ + w₂·2Δθ_r/π, plus R_g = 50 on reaching the
  ε = 0.03 m neighbourhood; w₁ = -0.15, w₂ = -1 (§4.2.3).
- **Episode**: ``terminated`` on reaching the target, ``truncated`` after 150 s.
- **Targets**: fixed (default (0, 0.5 m), Fig 4.5B) or random: ``target="random"``
  draws from the half ring of §4.2.3.3, g = (d cos α, d sin α) with d uniform in
  [0.3, 1] m and α uniform in [0, π], as written there (uniform in d and α, not in
  area).
- **Back-stepping**: :func:`back_step` is the reversibility map f(a) = (b_a1, b_a2, -c)
  of §4.2.3 (eq 6.2), in action space.
- **Simulator**: the design's ``[simulation]`` (``elements`` and ``steps_per_period``
  replace its resolution). nav2023 takes 125 elements and 60 steps per period with a
  graded restart at every period start, where the drive's rate jumps
  (``restart_steps = 3``; docs/rl.md, "The simulator's numerics").
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import _native, _raise_on_errors, _source, Design, loads

#: The half ring of random targets (§4.2.3.3): distance range (m), angle range (rad).
RANDOM_DISTANCE = (0.3, 1.0)
RANDOM_ANGLE = (0.0, np.pi)
#: The fixed target of §4.2.3.2, m.
FIXED_TARGET = (0.0, 0.5)

_OBS_LOW = np.array([-np.inf, -np.inf, -np.pi, -1.0, -1.0, -1.0, -1.0])
_OBS_HIGH = np.array([np.inf, np.inf, np.pi, 1.0, 1.0, 1.0, 1.0])


def back_step(action) -> np.ndarray:
    """The back-step action f(a) = (b_a1, b_a2, -c) (§4.2.3), in action space."""
    a = np.asarray(action, dtype=np.float64)
    out = a.copy()
    out[..., 2] = np.where(a[..., 2] >= 0.0, -1.0, 1.0)
    return out


def sample_target(rng: np.random.Generator) -> np.ndarray:
    """A target from the half ring of §4.2.3.3."""
    d = rng.uniform(*RANDOM_DISTANCE)
    alpha = rng.uniform(*RANDOM_ANGLE)
    return np.array([d * np.cos(alpha), d * np.sin(alpha)])


def _task(elements, steps_per_period, target_radius, time_limit, w1, w2, success_reward) -> dict:
    for name, v in (("elements", elements), ("steps_per_period", steps_per_period)):
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
            raise ValueError(f"{name} must be a positive int or None, not {v!r}")
    for name, v in (("target_radius", target_radius), ("time_limit", time_limit)):
        if not (isinstance(v, (int, float)) and v > 0):
            raise ValueError(f"{name} must be a positive number, not {v!r}")
    return dict(
        elements=elements,
        steps_per_period=steps_per_period,
        target_radius=float(target_radius),
        time_limit=float(time_limit),
        w1=float(w1),
        w2=float(w2),
        success_reward=float(success_reward),
    )


def _design(design) -> Design:
    return loads(_native.NAV2023_TOML, name="designs/nav2023.toml") if design is None else _source(design, None)


def _target_mode(target) -> np.ndarray | None:
    if isinstance(target, str):
        if target != "random":
            raise ValueError(f"target must be (x, y) in m or 'random', not {target!r}")
        return None
    t = np.asarray(target, dtype=np.float64)
    if t.shape != (2,) or not np.all(np.isfinite(t)):
        raise ValueError(f"target must be (x, y) in m or 'random', not {target!r}")
    return t


class NavigationEnv(gym.Env):
    """``snakec/Navigation-v0``: reach a target with the soft snake (see the module)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(
        self,
        design=None,
        *,
        overrides: dict | None = None,
        target="fixed",
        elements: int | None = None,
        steps_per_period: int | None = None,
        target_radius: float = 0.03,
        time_limit: float = 150.0,
        w1: float = -0.15,
        w2: float = -1.0,
        success_reward: float = 50.0,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 480),
    ):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        self._fixed = _target_mode(FIXED_TARGET if target == "fixed" else target)
        d = _design(design).with_overrides(overrides)
        task = _task(elements, steps_per_period, target_radius, time_limit, w1, w2, success_reward)
        report, native = _native.NavEnv.create(d.name, d.text, list(d.overrides), task)
        _raise_on_errors(report)
        self._env = native
        self.render_mode = render_mode
        self.render_size = tuple(render_size)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float64)
        self.observation_space = spaces.Box(_OBS_LOW, _OBS_HIGH, dtype=np.float64)
        #: b_m of eq 4.10, Pa; the actuation period T, s.
        self.max_bias = native.max_bias()
        self.period = native.period()

    def _info(self) -> dict[str, Any]:
        x, y, heading = self._env.pose()
        return {
            "pose": np.array([x, y, heading]),
            "time": self._env.time(),
            "distance": self._env.distance(),
            "target": np.array(self._env.target()),
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        target = None if options is None else options.get("target")
        if target is not None:
            target = _target_mode(target)
        elif self._fixed is not None:
            target = self._fixed
        else:
            target = sample_target(self.np_random)
        obs = self._env.reset(float(target[0]), float(target[1]))
        return obs, self._info()

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (3,):
            raise ValueError(f"an action is (a0, a1, a2), shape (3,), not {np.shape(action)}")
        obs, reward, terminated, truncated = self._env.step(float(a[0]), float(a[1]), float(a[2]))
        info = self._info()
        info["success"] = terminated
        return obs, reward, terminated, truncated, info

    def render(self):
        if self.render_mode == "rgb_array":
            w, h = self.render_size
            return self._env.render(w, h)
        return None

    @staticmethod
    def back_step(action) -> np.ndarray:
        """f(a) of §4.2.3 (see :func:`back_step`)."""
        return back_step(action)


def _wrap(a):
    w = np.mod(a + np.pi, 2 * np.pi) - np.pi
    return np.where(w <= -np.pi, np.pi, w)


class NavigationGoalEnv(NavigationEnv):
    """``snakec/NavigationGoal-v0``: the same task with a goal-conditioned observation,
    for HER-style learners: ``observation`` = (X̄, Ȳ, θ̄ in (-π, π], the four bias
    history entries), ``achieved_goal`` = (X̄, Ȳ), ``desired_goal`` = the target.

    :meth:`compute_reward` recomputes eq 4.13–4.14 for any goal; the deflection term
    needs the heading, which it reads from ``info["pose"]`` (the step's own info)."""

    def __init__(self, design=None, *, target="random", **kw):
        super().__init__(design, target=target, **kw)
        obs = spaces.Box(_OBS_LOW, _OBS_HIGH, dtype=np.float64)
        goal = spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float64)
        self.observation_space = spaces.Dict({"observation": obs, "achieved_goal": goal, "desired_goal": goal})
        self._w = (kw.get("w1", -0.15), kw.get("w2", -1.0), kw.get("success_reward", 50.0), kw.get("target_radius", 0.03))

    def _goal_obs(self, obs: np.ndarray) -> dict:
        x, y, heading = self._env.pose()
        observation = np.concatenate([[x, y, float(_wrap(heading))], obs[3:]])
        return {
            "observation": observation,
            "achieved_goal": np.array([x, y]),
            "desired_goal": np.array(self._env.target()),
        }

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = super().reset(seed=seed, options=options)
        return self._goal_obs(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = super().step(action)
        return self._goal_obs(obs), reward, terminated, truncated, info

    def compute_reward(self, achieved_goal, desired_goal, info):
        """Eq 4.13–4.14 for achieved and desired goals (batched on the leading axes),
        with ΔL₀ the goal's distance from the episode's start at the origin."""
        w1, w2, rg, eps = self._w
        a = np.asarray(achieved_goal, dtype=np.float64)
        g = np.asarray(desired_goal, dtype=np.float64)
        if isinstance(info, dict):
            heading = np.asarray(info["pose"])[..., 2]
        else:
            heading = np.array([i["pose"][2] for i in np.ravel(info)]).reshape(a.shape[:-1])
        d = g - a
        dl = np.hypot(d[..., 0], d[..., 1])
        dl0 = np.maximum(np.hypot(g[..., 0], g[..., 1]), 1e-12)
        dth = np.abs(_wrap(np.arctan2(d[..., 1], d[..., 0]) - heading))
        dr = np.where(dth <= np.pi / 2, dth, np.pi - dth)
        return w1 * dl / dl0 + w2 * 2.0 * dr / np.pi + np.where(dl <= eps, rg, 0.0)


class NavigationVectorEnv(VectorEnv):
    """B navigation environments stepped together in Rust, in parallel, without the
    GIL, with Gymnasium's next-step autoreset. Environment i draws its random targets
    from its own generator, seeded with ``seed + i`` as ``SyncVectorEnv`` seeds its
    environments, so B single environments give the same trajectories bit for bit."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int,
        design=None,
        *,
        overrides: dict | None = None,
        target="fixed",
        elements: int | None = None,
        steps_per_period: int | None = None,
        target_radius: float = 0.03,
        time_limit: float = 150.0,
        w1: float = -0.15,
        w2: float = -1.0,
        success_reward: float = 50.0,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 480),
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive int, not {num_envs!r}")
        self._fixed = _target_mode(FIXED_TARGET if target == "fixed" else target)
        d = _design(design).with_overrides(overrides)
        task = _task(elements, steps_per_period, target_radius, time_limit, w1, w2, success_reward)
        report, native = _native.NavBatch.create(d.name, d.text, list(d.overrides), task, num_envs)
        _raise_on_errors(report)
        self._batch = native
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.render_size = tuple(render_size)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(3,), dtype=np.float64)
        self.single_observation_space = spaces.Box(_OBS_LOW, _OBS_HIGH, dtype=np.float64)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.max_bias = native.max_bias()
        self._rngs = [np.random.default_rng() for _ in range(num_envs)]
        self._autoreset = np.zeros(num_envs, dtype=bool)

    def _targets(self, which: np.ndarray) -> np.ndarray:
        out = np.zeros((self.num_envs, 2))
        for i in np.flatnonzero(which):
            out[i] = self._fixed if self._fixed is not None else sample_target(self._rngs[i])
        return out

    def reset(self, *, seed: int | list[int] | None = None, options: dict | None = None):
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: {len(seeds)} seeds for {self.num_envs} environments")
            self._rngs = [gym.utils.seeding.np_random(s)[0] for s in seeds]
        targets = self._targets(np.ones(self.num_envs, dtype=bool))
        if options is not None and options.get("target") is not None:
            targets[:] = _target_mode(options["target"])
        self._autoreset[:] = False
        obs = self._batch.reset(targets)
        return obs, {}

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.num_envs, 3)
        mask = self._autoreset.copy()
        obs, rewards, terminated, truncated, poses = self._batch.step(a, mask, self._targets(mask))
        self._autoreset = terminated | truncated
        return obs, rewards, terminated, truncated, {"pose": poses}

    def render(self):
        if self.render_mode == "rgb_array":
            w, h = self.render_size
            return tuple(self._batch.render(i, w, h) for i in range(self.num_envs))
        return None
