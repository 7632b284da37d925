"""Side-by-side benchmark of the navigation environment (issue 12's goal): snakec's
native environment against the straightforward NumPy port in bench/nav_env_numpy.py.

1. Same trajectory: both play the same random actions from the same start, and the
   observations must agree (to 1e-9 m over the compared periods).
2. Speed, one step = one drive period: the NumPy port (one environment, 125 × 100 without
   restart, the scheme it ports), one native environment at that resolution and at the
   design's (nav2023: 125 × 60 with a restart at each period start), and the native
   batch of 64 at the design's (the vector environment's engine, on all cores, GIL
   released). Each figure is the best of several timings (3 for the port, 5 for the
   native ones), each from a reset.

Run with the project's venv: .venv-validators/bin/python bench/nav_env.py
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
import gymnasium as gym  # noqa: E402

import snakec  # noqa: E402,F401
from snakec.envs.navigation import NavigationVectorEnv  # noqa: E402
from nav_env_numpy import NumpyNavEnv  # noqa: E402


def actions(n, seed=0):
    return np.random.default_rng(seed).uniform(-1, 1, (n, 3))


#: The port's scheme: BDF2 through the period starts.
PORTED = {"simulation.restart_steps": 0}


def same_trajectory(periods: int, elements: int, steps: int) -> float:
    env = gym.make(
        "snakec/Navigation-v0", target=(3.0, 3.0), elements=elements, steps_per_period=steps, overrides=PORTED
    ).unwrapped
    env.reset(seed=0)
    ref = NumpyNavEnv(elements, steps)
    ref.reset((3.0, 3.0))
    worst = 0.0
    for a in actions(periods):
        o, *_ = env.step(a)
        s, *_ = ref.step(a[0] * ref.max_bias, a[1] * ref.max_bias, a[2])
        s = s.copy()
        s[3:] /= ref.max_bias
        worst = max(worst, float(np.max(np.abs(o[:3] - s[:3]))), float(np.max(np.abs(o[3:] - s[3:]))))
    return worst


def rate(step, n, repeats=1, reset=lambda: None) -> float:
    """Steps per second of `n` calls of `step`, the best of `repeats` timings, each
    after `reset` (so that no episode ends inside one): the machine's speed drifts
    between runs, and the best is the least disturbed."""
    best = 0.0
    for _ in range(repeats):
        reset()
        t = time.perf_counter()
        for i in range(n):
            step(i)
        best = max(best, n / (time.perf_counter() - t))
    return best


def main():
    elements, steps = 125, 100  # the NumPy port's resolution (nav2023's before the restart)
    worst = same_trajectory(10, elements, steps)
    print(f"same trajectory over 10 periods: largest difference {worst:.2e}")
    assert worst < 1e-9, worst

    acts = actions(200)
    ref = NumpyNavEnv(elements, steps)
    ref.reset((3.0, 3.0))
    numpy_rate = rate(
        lambda i: ref.step(acts[i, 0] * ref.max_bias, acts[i, 1] * ref.max_bias, acts[i, 2]), 5, 3,
        lambda: ref.reset((3.0, 3.0)),
    )

    env = gym.make(
        "snakec/Navigation-v0", target=(3.0, 3.0), elements=elements, steps_per_period=steps, overrides=PORTED
    ).unwrapped
    env.reset(seed=0)
    ported = rate(lambda i: env.step(acts[i % 200]), 100, 5, lambda: env.reset(seed=0))

    env = gym.make("snakec/Navigation-v0", target=(3.0, 3.0)).unwrapped
    env.reset(seed=0)
    single = rate(lambda i: env.step(acts[i % 200]), 100, 5, lambda: env.reset(seed=0))

    batch = 64
    venv = NavigationVectorEnv(batch, target=(3.0, 3.0))
    venv.reset(seed=0)
    ba = np.random.default_rng(1).uniform(-1, 1, (batch, 3))
    vec = batch * rate(lambda i: venv.step(ba), 10, 5, lambda: venv.reset(seed=0))

    print(f"NumPy port, 1 env:        {numpy_rate:10.1f} steps/s")
    print(f"snakec, 1 env, 125x100:   {ported:10.1f} steps/s  ({ported / numpy_rate:.0f}x)")
    print(f"snakec, 1 env:            {single:10.1f} steps/s  ({single / numpy_rate:.0f}x)")
    print(f"snakec, batch {batch} ({os.cpu_count()} cores): {vec:10.1f} steps/s  ({vec / numpy_rate:.0f}x)")


if __name__ == "__main__":
    main()
