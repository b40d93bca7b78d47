"""ReachEnv: one benchmark episode with the gymnasium API (docs/python.md, "ReachEnv")."""

import numpy as np

from . import _evade
from .spaces import Box


class ReachEnv(_evade.ReachEnv):
    """The UR5e reach-with-moving-obstacle benchmark (shared/benchmark.md), one environment.

    reset(seed=None, options=None) -> (obs, info); reset(seed=s) restarts seed s's episodes at
    episode 0, options={"episode": k} jumps to episode k: episode k of seed s is the episode
    `evade eval` runs as episode k of seed s. seed=None at construction means 0.
    step(action) -> (obs, reward, terminated, truncated, info): action is 6 float32/float64
    values in policy units, clipped to [-1, 1] (as VecEnv, the trainer's environment); a NaN or
    infinite action, a wrong shape or dtype raises ValueError, stepping after the end
    RuntimeError. truncated is the time limit (max_steps = 1500 control steps); terminated is
    success, collision or boundary. info: outcome, clearance (smallest robot-obstacle clearance
    so far, m), steps, seed, episode, and the contact report (as `evade eval --json`) after a
    collision.
    """

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, dataset="combined", obs_layout="rich", perception="ideal", seed=None, *,
                 obstacle=True, observation_noise=True, action_noise=True):
        super().__init__(dataset, obs_layout, perception, 0 if seed is None else int(seed),
                         obstacle, observation_noise, action_noise)
        self.observation_space = Box(-np.inf, np.inf, (self.obs_dim,), np.float32)
        self.action_space = Box(-1.0, 1.0, (6,), np.float32)
        self.spec = None

    @property
    def unwrapped(self):
        return self

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
