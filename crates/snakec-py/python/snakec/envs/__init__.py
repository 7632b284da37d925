"""Gymnasium environments, registered when snakec is imported:

- ``snakec/Navigation-v0``: chapter 4's locomotion and navigation task
  (:class:`~snakec.envs.navigation.NavigationEnv`), with a native vector environment
  (``gymnasium.make_vec("snakec/Navigation-v0", num_envs=B, vectorization_mode="vector_entry_point")``);
- ``snakec/NavigationGoal-v0``: the same task goal-conditioned, for HER-style learners
  (:class:`~snakec.envs.navigation.NavigationGoalEnv`);
- ``snakec/ArmReach-v0``: goal-conditioned reaching with the cable arm
  (:class:`~snakec.envs.arm_reach.ArmReachEnv`).
"""

from gymnasium.envs.registration import register, registry

from .arm_reach import ArmReachEnv
from .navigation import NavigationEnv, NavigationGoalEnv, NavigationVectorEnv, back_step

__all__ = ["ArmReachEnv", "NavigationEnv", "NavigationGoalEnv", "NavigationVectorEnv", "back_step"]

_ENVS = {
    "snakec/Navigation-v0": dict(
        entry_point="snakec.envs.navigation:NavigationEnv",
        vector_entry_point="snakec.envs.navigation:NavigationVectorEnv",
    ),
    "snakec/NavigationGoal-v0": dict(entry_point="snakec.envs.navigation:NavigationGoalEnv"),
    "snakec/ArmReach-v0": dict(entry_point="snakec.envs.arm_reach:ArmReachEnv"),
}

for _id, _kw in _ENVS.items():
    if _id not in registry:
        register(id=_id, **_kw)
