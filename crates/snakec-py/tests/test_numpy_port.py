"""bench/nav_env_numpy.py, the NumPy port the benchmark compares against, gives the
same trajectory as the native environment: a slower copy of the same environment,
not another one."""

import sys

import gymnasium as gym
import numpy as np

from conftest import ROOT

sys.path.insert(0, str(ROOT / "bench"))
from nav_env_numpy import NumpyNavEnv  # noqa: E402


def test_the_numpy_port_follows_the_native_environment():
    elements, steps = 40, 25
    # The port runs BDF2 through the period starts, without nav2023's restart.
    env = gym.make(
        "snakec/Navigation-v0",
        target=(1.0, 2.0),
        elements=elements,
        steps_per_period=steps,
        overrides={"simulation.restart_steps": 0},
    ).unwrapped
    env.reset(seed=0)
    ref = NumpyNavEnv(elements, steps)
    ref.reset((1.0, 2.0))
    for a in np.random.default_rng(3).uniform(-1, 1, (6, 3)):
        o, r, *_ = env.step(a)
        s, r_ref, *_ = ref.step(a[0] * ref.max_bias, a[1] * ref.max_bias, a[2])
        s = s.copy()
        s[3:] /= ref.max_bias
        np.testing.assert_allclose(o, s, rtol=0, atol=1e-12)
        assert abs(r - r_ref) < 1e-12
