"""Training throughput of snakec's DDPG against Stable-Baselines3's on the same
environment, one core each (issue 13's speed goal: at least 2x SB3 per core).

Opt-in, not in CI: SB3 needs torch, a 5 GB install with CUDA. Set it up once in its
own venv beside the snakec wheel, e.g.

    python3.11 -m venv /tmp/sb3 && /tmp/sb3/bin/pip install stable-baselines3==2.9.2 \
        target/wheels/snakec-*.whl
    /tmp/sb3/bin/python bench/sb3_ddpg.py --episodes 20

Both learners get the same work on the fixed-target task (0, 0.5 m) of designs/nav2023.toml:
- the same native environment at the trainer's resolution (125 elements, 100 steps per
  period, no restart), stepped from Python for SB3 through
  `gymnasium.make("snakec/Navigation-v0")` and from Rust for `snakec.train`;
- 64-64 actor and critic, batch 256, 40 gradient steps after each episode, updates
  from the first 256 transitions on, gamma 0.98, tau 0.05, Gaussian noise 0.2;
- one core: the process is pinned to CPU 0 and torch to one thread.
Throughput is environment steps and gradient steps per second of wall time; the
environment alone (random actions, same episodes) is timed too, so the learners'
own cost is the difference.
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import DDPG
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import NormalActionNoise

import snakec

BATCH, UPDATES, WARMUP = 256, 40, 256
ELEMENTS = 125


def make_env(steps_per_period: int):
    # The trainer's simulator (its config's env section: 125 elements, no restart at
    # period starts), so that both learners step the same model.
    return gym.make(
        "snakec/Navigation-v0",
        target="fixed",
        elements=ELEMENTS,
        steps_per_period=steps_per_period,
        overrides={"simulation.restart_steps": 0},
    )


class Episodes(BaseCallback):
    """Stops SB3 at the first step after a number of finished episodes, so that the
    last episode's gradient steps have run (as in `snakec train`'s last epoch)."""

    def __init__(self, episodes: int):
        super().__init__()
        self.episodes, self.done = episodes, 0

    def _on_step(self) -> bool:
        if self.done >= self.episodes:
            return False
        self.done += int(np.sum(self.locals["dones"]))
        return True


def sb3(episodes: int, steps_per_period: int, seed: int):
    env = make_env(steps_per_period)
    model = DDPG(
        "MlpPolicy",
        env,
        learning_rate=1e-3,
        buffer_size=1_000_000,
        learning_starts=WARMUP,
        batch_size=BATCH,
        tau=0.05,
        gamma=0.98,
        train_freq=(1, "episode"),
        gradient_steps=UPDATES,
        action_noise=NormalActionNoise(np.zeros(3), 0.2 * np.ones(3)),
        policy_kwargs={"net_arch": [64, 64]},
        seed=seed,
        device="cpu",
    )
    stop = Episodes(episodes)
    t0 = time.perf_counter()
    # The step budget is only an upper bound: the callback stops at the episode count.
    model.learn(total_timesteps=(episodes + 1) * 150, callback=stop)
    wall = time.perf_counter() - t0
    # The stopping step began an episode that did not count.
    return wall, model.num_timesteps - 1, model._n_updates


def ours(episodes: int, steps_per_period: int, seed: int):
    t0 = time.perf_counter()
    # No run folder: the files are not part of the learner's cost.
    run = snakec.train(
        algo="ddpg", task="fixed", epochs=episodes, seed=seed, elements=ELEMENTS, steps_per_period=steps_per_period
    )
    wall = time.perf_counter() - t0
    steps = int(np.sum(run.log["steps"]))
    return wall, steps, run


def env_only(episodes: int, steps_per_period: int, seed: int):
    env = make_env(steps_per_period)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    steps, done, t0 = 0, 0, time.perf_counter()
    while done < episodes:
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 3))
        steps += 1
        if term or trunc:
            done += 1
            env.reset()
    return time.perf_counter() - t0, steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--steps-per-period", type=int, default=100, help="the trainer's default: 100")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    torch.set_num_threads(1)
    print(f"{a.episodes} episodes of the fixed-target task, one core, torch {torch.__version__}")
    ew, es = env_only(a.episodes, a.steps_per_period, a.seed)
    print(f"environment alone (random actions): {es} steps in {ew:.1f} s, {es / ew:.0f} steps/s")
    rows = []
    sw, ss, su = sb3(a.episodes, a.steps_per_period, a.seed)
    rows.append(("SB3 DDPG", sw, ss, su))
    ow, os_, run = ours(a.episodes, a.steps_per_period, a.seed)
    # snakec's log has no update count: every epoch once the buffer holds the warm-up does UPDATES.
    filled = np.cumsum(run.log["steps"]) >= WARMUP
    rows.append(("snakec DDPG", ow, os_, int(np.sum(filled)) * UPDATES))
    print(f"{'learner':<12} {'wall s':>8} {'env steps':>10} {'updates':>8} {'steps/s':>8} {'updates/s':>10} {'learner ms/update':>18}")
    for name, w, s, u in rows:
        # The learner's own time: the wall time less the environment's share at the measured rate.
        own = max(w - s * ew / es, 0.0)
        print(f"{name:<12} {w:8.1f} {s:10d} {u:8d} {s / w:8.1f} {u / w:10.1f} {1e3 * own / max(u, 1):18.2f}")
    (_, w0, s0, _), (_, w1, s1, _) = rows
    print(f"snakec / SB3, environment steps per second: {(s1 / w1) / (s0 / w0):.2f}x")


if __name__ == "__main__":
    main()
