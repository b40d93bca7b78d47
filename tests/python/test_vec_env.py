"""VecEnv: batched shapes, autoreset, thread-count independence, equality with ReachEnv rows."""

import threading

import numpy as np
import pytest

import evade


def _actions(n, steps, seed=0):
    return np.random.default_rng(seed).uniform(-1, 1, (steps, n, 6)).astype(np.float32)


def test_shapes_and_dtypes():
    env = evade.VecEnv(num_envs=4, dataset="3d", obs_layout="rich", seed=1)
    obs, info = env.reset()
    assert obs.shape == (4, 32) and obs.dtype == np.float32 and info == {}
    assert env.single_observation_space.shape == (32,)
    assert env.observation_space.shape == (4, 32) and env.action_space.shape == (4, 6)
    obs, rew, term, trunc, info = env.step(env.action_space.sample())
    assert obs.shape == (4, 32) and rew.shape == (4,) and rew.dtype == np.float32
    assert term.dtype == np.bool_ and trunc.dtype == np.bool_ and term.shape == trunc.shape == (4,)
    assert info["final_observation"].shape == (4, 32) and info["_final_observation"].dtype == np.bool_
    assert env.total_steps == 4


def test_rows_step_like_reach_envs():
    n, steps = 3, 60
    vec = evade.VecEnv(num_envs=n, seed=9, threads=2)
    singles = [evade.ReachEnv(seed=9) for _ in range(n)]
    obs = vec.reset()[0]
    for i, env in enumerate(singles):  # row i's episode k is episode i << 32 | k
        np.testing.assert_array_equal(env.reset(options={"episode": i << 32})[0], obs[i])
    for actions in _actions(n, steps):
        obs, rew, term, trunc, _ = vec.step(actions)
        for i, env in enumerate(singles):
            o, r, t, tr, _ = env.step(actions[i])
            assert not (t or tr), "an episode ended within the compared steps"
            np.testing.assert_array_equal(o, obs[i])
            assert np.float32(r) == rew[i]


def test_autoreset_keeps_the_final_observation():
    env = evade.VecEnv(num_envs=4, dataset="1d", seed=3, obstacle=True)
    env.reset()
    zero = np.zeros((4, 6), np.float32)
    ended = 0
    for _ in range(1500):
        obs, _, term, trunc, info = env.step(zero)
        done = term | trunc
        np.testing.assert_array_equal(info["_final_observation"], done)
        for i in np.flatnonzero(done):
            ended += 1
            assert info["outcome"][i] != "running" and info["episode_steps"][i] > 0
            assert not np.array_equal(info["final_observation"][i], obs[i])
        for i in np.flatnonzero(~done):
            assert info["outcome"][i] == "running" and info["episode_steps"][i] == 0
        if ended >= 4:
            break
    assert ended >= 4  # with zero actions most 1d episodes end by collision within 1500 steps


def test_same_result_for_any_thread_count():
    runs = []
    for threads in (1, 2):
        env = evade.VecEnv(num_envs=5, seed=4, threads=threads)
        env.reset()
        for actions in _actions(5, 40, seed=1):
            out = env.step(actions)
        runs.append(out)
    for a, b in zip(runs[0][:4], runs[1][:4]):
        np.testing.assert_array_equal(a, b)


def test_reset_restarts_the_streams():
    env = evade.VecEnv(num_envs=2, seed=5)
    first = env.reset()[0]
    env.step(np.zeros((2, 6), np.float32))
    np.testing.assert_array_equal(env.reset()[0], first)
    assert not np.array_equal(env.reset(seed=6)[0], first) and env.seed == 6


def test_steps_from_python_threads():
    # The GIL is released while the C++ pool steps: two Python threads stepping two batches.
    envs = [evade.VecEnv(num_envs=2, seed=s) for s in (1, 2)]
    errors = []

    def run(env):
        try:
            for _ in range(50):
                env.step(np.zeros((2, 6), np.float32))
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=run, args=(e,)) for e in envs]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and all(e.total_steps == 100 for e in envs)


def test_bad_input():
    env = evade.VecEnv(num_envs=2)
    with pytest.raises(ValueError, match=r"actions: shape \(2, 5\), expected \(2, 6\)"):
        env.step(np.zeros((2, 5), np.float32))
    with pytest.raises(ValueError, match=r"actions: shape \(6,\), expected \(2, 6\)"):
        env.step(np.zeros(6, np.float32))
    bad = np.zeros((2, 6), np.float32)
    bad[1, 3] = np.nan
    with pytest.raises(ValueError, match=r"actions\[9\]: nan is not finite"):
        env.step(bad)
    with pytest.raises(ValueError, match="actions: dtype bool not accepted"):
        env.step(np.zeros((2, 6), bool))
    assert env.total_steps == 0
    with pytest.raises(ValueError, match="num_envs must be >= 1"):
        evade.VecEnv(num_envs=0)
    with pytest.raises(ValueError, match="threads must be >= 1, got 0"):
        evade.VecEnv(num_envs=2, threads=0)
    with pytest.raises(ValueError, match="dataset: unknown dataset 'x'"):
        evade.VecEnv(dataset="x")
