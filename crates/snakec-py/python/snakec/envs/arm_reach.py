"""``snakec/ArmReach-v0``: goal-conditioned reaching with the cable arm of chapter 6.

The arm is an arm design (default: ``designs/arm2.toml``, two sections of three
cables), posed in Rust by the immersed-cable statics (eq 6.1–6.21) and its forward
kinematics (eq 6.22–6.23).

- **Action**: one contraction increment per cable, in [-1, 1] × ``max_increment``
  (default 1 mm), section-major. Contractions (pulled in: positive) stay within
  ±d·120°. Each section takes the bend whose statics cable lengths best match its
  contractions (least squares); ``info["misfit"]`` is the rms mismatch, large when
  cables are pulled against each other.
- **Observation** (a ``Dict``): ``observation`` = (tip, m; each section's bend vector
  φ_b·(cos γ, sin γ), rad; the contractions as fractions of their limit),
  ``achieved_goal`` = the tip, ``desired_goal`` = the goal.
- **Reward**: -1 until the tip is within ``tolerance`` (5 mm) of the goal, then 0
  (``reward_type="dense"``: minus the distance). :meth:`ArmReachEnv.compute_reward`
  recomputes it for any goal (HER).
- **Episode**: 50 steps, truncated; reaching the goal does not end it.
- **Goals**: the tip of the arm posed with bends uniform in [0, ``goal_max_bend``]
  (default 90°) and directions uniform in [0, 2π) per section, so every goal is
  reachable.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _native, _raise_on_errors, _source, loads


class ArmReachEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        design=None,
        *,
        overrides: dict | None = None,
        max_increment: float = 1e-3,
        tolerance: float = 5e-3,
        max_steps: int = 50,
        reward_type: str = "sparse",
        goal_max_bend: float = np.pi / 2,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (480, 480),
    ):
        if reward_type not in ("sparse", "dense"):
            raise ValueError(f"reward_type must be 'sparse' or 'dense', not {reward_type!r}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', not {render_mode!r}")
        for name, v in (("max_increment", max_increment), ("tolerance", tolerance), ("goal_max_bend", goal_max_bend)):
            if not (isinstance(v, (int, float)) and v > 0):
                raise ValueError(f"{name} must be a positive number, not {v!r}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"max_steps must be a positive int, not {max_steps!r}")
        d = loads(_native.ARM2_TOML, name="designs/arm2.toml") if design is None else _source(design, None)
        d = d.with_overrides(overrides)
        report, native = _native.ArmReach.create(
            d.name, d.text, list(d.overrides), float(max_increment), float(tolerance), max_steps, reward_type == "dense"
        )
        _raise_on_errors(report)
        self._env = native
        self.sections, self.cables = native.shape()
        self.tolerance = float(tolerance)
        self.reward_type = reward_type
        self.goal_max_bend = float(goal_max_bend)
        self.render_mode = render_mode
        self.render_size = tuple(render_size)
        n = self.sections * self.cables
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float64)
        width = 3 + 2 * self.sections + n
        low = np.concatenate([np.full(3, -np.inf), np.full(2 * self.sections, -np.pi), np.full(n, -1.0)])
        high = -low
        goal = spaces.Box(-np.inf, np.inf, shape=(3,), dtype=np.float64)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(low, high, shape=(width,), dtype=np.float64),
                "achieved_goal": goal,
                "desired_goal": goal,
            }
        )
        self._limit = native.max_contraction()

    def _obs(self) -> dict:
        tip = np.array(self._env.tip())
        obs = np.concatenate([tip, self._env.bend_vectors(), self._env.contractions() / self._limit])
        return {"observation": obs, "achieved_goal": tip, "desired_goal": np.array(self._env.goal())}

    def sample_goal(self) -> np.ndarray:
        bends = [
            (self.np_random.uniform(0.0, self.goal_max_bend), self.np_random.uniform(0.0, 2 * np.pi))
            for _ in range(self.sections)
        ]
        return np.array(self._env.tip_of(bends))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        goal = None if options is None else options.get("goal")
        goal = self.sample_goal() if goal is None else np.asarray(goal, dtype=np.float64)
        if goal.shape != (3,) or not np.all(np.isfinite(goal)):
            raise ValueError(f"goal must be (x, y, z) in m, not {goal!r}")
        self._env.reset(*map(float, goal))
        obs = self._obs()
        return obs, {"is_success": bool(np.linalg.norm(obs["achieved_goal"] - goal) <= self.tolerance), "misfit": 0.0}

    def step(self, action):
        a = np.ascontiguousarray(action, dtype=np.float64).reshape(-1)
        reward, success, truncated, misfit = self._env.step(a)
        return self._obs(), reward, False, truncated, {"is_success": success, "misfit": misfit}

    def compute_reward(self, achieved_goal, desired_goal, info):
        d = np.linalg.norm(np.asarray(achieved_goal) - np.asarray(desired_goal), axis=-1)
        if self.reward_type == "dense":
            return -d
        return -(d > self.tolerance).astype(np.float64)

    def render(self):
        if self.render_mode == "rgb_array":
            return self._env.render(*self.render_size)
        return None
