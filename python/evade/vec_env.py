"""VecEnv: num_envs benchmark environments stepped together on the C++ thread pool."""

import numpy as np

from . import _evade
from .spaces import Box


class VecEnv(_evade.VecEnv):
    """Batched ReachEnvs (train/sim/vec_env.hpp, the trainer's environment), gymnasium-vector style.

    step(actions[num_envs, 6]) -> (obs[num_envs, obs_dim], rewards, terminated, truncated, info)
    runs in C++ on `threads` workers with the GIL released. Autoreset in the same step (as
    gymnasium 0.29's vector environments): where an episode ended, obs is already the next
    episode's first observation and info["final_observation"][i] (valid where
    info["_final_observation"][i]) the last one; info["outcome"], ["episode_steps"] and
    ["episode_return"] describe the ended episode. Environment i's episode k is
    episode_rng(seed, i << 32 | k), whatever the thread count. reset(seed=None) restarts every
    environment's episode stream (of `seed` when given) and returns (obs, {}).
    """

    def __init__(self, num_envs=10, dataset="combined", obs_layout="rich", perception="ideal",
                 seed=None, threads=2, *, obstacle=True, observation_noise=True,
                 action_noise=True):
        super().__init__(int(num_envs), dataset, obs_layout, perception,
                         0 if seed is None else int(seed), int(threads), obstacle,
                         observation_noise, action_noise)
        n, d = self.num_envs, self.obs_dim
        self.single_observation_space = Box(-np.inf, np.inf, (d,), np.float32)
        self.single_action_space = Box(-1.0, 1.0, (6,), np.float32)
        self.observation_space = Box(-np.inf, np.inf, (n, d), np.float32)
        self.action_space = Box(-1.0, 1.0, (n, 6), np.float32)

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
