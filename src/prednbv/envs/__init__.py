"""Gymnasium environments. Importing ``prednbv`` (or this package) registers ``prednbv/NBV-v0``.

>>> import gymnasium as gym
>>> import prednbv
>>> env = gym.make("prednbv/NBV-v0", object_class="rocket", camera=(64, 48), max_episode_steps=10)
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
"""

from __future__ import annotations

import gymnasium

from prednbv.envs.nbv import DEFAULT_VIEW_BUDGET, NBVEnv

ENV_ID = "prednbv/NBV-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="prednbv.envs.nbv:NBVEnv", max_episode_steps=DEFAULT_VIEW_BUDGET)

__all__ = ["DEFAULT_VIEW_BUDGET", "ENV_ID", "NBVEnv"]
