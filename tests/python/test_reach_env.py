"""ReachEnv: gymnasium API conformance, seeding, episode identity with `evade eval`, bad input."""

import json

import numpy as np
import pytest

import evade
from conftest import run_cli


def test_shapes_dtypes_and_spaces():
    env = evade.ReachEnv(dataset="2d", obs_layout="rich", seed=3)
    obs, info = env.reset()
    assert obs.shape == (32,) and obs.dtype == np.float32
    assert env.observation_space.shape == (32,) and env.observation_space.dtype == np.float32
    assert env.action_space.shape == (6,) and env.action_space.dtype == np.float32
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    assert env.observation_space.contains(obs)
    action = env.action_space.sample()
    assert env.action_space.contains(action)
    obs, reward, terminated, truncated, info = env.step(action)
    assert obs.shape == (32,) and obs.dtype == np.float32
    assert isinstance(reward, float)
    assert isinstance(terminated, bool) and isinstance(truncated, bool)
    assert {"outcome", "clearance", "steps", "seed", "episode"} <= set(info)
    assert info["steps"] == 1 and info["outcome"] == "running"
    paper = evade.ReachEnv(obs_layout="paper")
    assert paper.reset()[0].shape == (20,) and paper.observation_space.shape == (20,)
    env.close()


def test_reset_determinism_and_seeding():
    a, b = evade.ReachEnv(seed=11), evade.ReachEnv(seed=11)
    oa, ob = a.reset()[0], b.reset()[0]
    np.testing.assert_array_equal(oa, ob)
    actions = np.random.default_rng(0).uniform(-1, 1, (50, 6)).astype(np.float32)
    for act in actions:
        ra, rb = a.step(act), b.step(act)
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[1] == rb[1]
    # reset(seed=s) restarts s at episode 0; other seeds and the next episode differ.
    np.testing.assert_array_equal(a.reset(seed=11)[0], oa)
    assert a.reset()[1]["episode"] == 1
    assert not np.array_equal(a.reset(seed=12)[0], oa)
    # options={"episode": k} is the k-th reset of the seed.
    c = evade.ReachEnv(seed=11)
    for _ in range(3):
        third, info = c.reset()
    assert info["episode"] == 2
    np.testing.assert_array_equal(evade.ReachEnv().reset(seed=11, options={"episode": 2})[0], third)
    with pytest.raises(ValueError, match="reset: unknown option 'episodes'"):
        c.reset(options={"episodes": 1})


def _run_zero(env, **reset_args):
    env.reset(**reset_args)
    ret, zero = 0.0, np.zeros(6, np.float32)
    while True:
        obs, reward, terminated, truncated, info = env.step(zero)
        ret += reward
        if terminated or truncated:
            return terminated, truncated, info, ret


def test_truncated_at_the_time_limit():
    env = evade.ReachEnv(dataset="2d", obstacle=False, observation_noise=False,
                         action_noise=False)
    terminated, truncated, info, _ = _run_zero(env, seed=1)
    assert info["steps"] == evade.max_steps == 1500
    assert truncated and not terminated and info["outcome"] == "timeout"
    with pytest.raises(RuntimeError, match="ReachEnv::step after the episode ended"):
        env.step(np.zeros(6, np.float32))


def test_terminated_by_collision_with_contact_report():
    env = evade.ReachEnv(dataset="1d", seed=5)
    env.reset()
    while True:  # every joint at full speed folds the arm into itself
        obs, reward, terminated, truncated, info = env.step(np.ones(6, np.float32))
        if terminated or truncated:
            break
    assert terminated and not truncated and info["outcome"] == "collision-self"
    contact = info["contact"]
    assert {"kind", "geometry", "other_geometry", "time", "step", "depth", "point",
            "robot_speed", "relative_speed", "moving"} <= set(contact)
    assert contact["kind"] == "self" and contact["step"] == info["steps"]
    assert contact["depth"] <= 0 and reward < 0


def test_episode_k_of_seed_s_is_evade_eval_episode(tmp_dir):
    out = tmp_dir / "zero.json"
    run_cli("eval", "--controller", "zero", "--dataset", "2d", "--seeds", "2", "--episodes", "3",
            "--seed-base", "77", "--threads", "1", "--json", out)
    report = json.loads(out.read_text())
    env = evade.ReachEnv(dataset="2d")
    for ep in report["episodes"]:
        _, _, info, ret = _run_zero(env, seed=ep["seed"], options={"episode": ep["index"]})
        assert info["outcome"] == ep["outcome"]
        assert info["steps"] == ep["steps"]
        assert info["clearance"] == ep["min_clearance"]
        assert ret == pytest.approx(ep["return"], rel=1e-12, abs=1e-9)


def test_bad_actions_raise_value_error():
    env = evade.ReachEnv()
    with pytest.raises(RuntimeError, match=r"ReachEnv.step before reset\(\)"):
        env.step(np.zeros(6, np.float32))
    env.reset()
    with pytest.raises(ValueError, match=r"action: shape \(5,\), expected \(6,\)"):
        env.step(np.zeros(5, np.float32))
    with pytest.raises(ValueError, match=r"action: shape \(1, 6\), expected \(6,\)"):
        env.step(np.zeros((1, 6), np.float32))
    with pytest.raises(ValueError, match="action: dtype int64 not accepted"):
        env.step(np.zeros(6, np.int64))
    with pytest.raises(ValueError, match=r"action\[2\]: nan is not finite"):
        env.step(np.array([0, 0, np.nan, 0, 0, 0], np.float32))
    with pytest.raises(ValueError, match=r"action\[0\]: inf is not finite"):
        env.step([np.inf, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match="action: not a sequence of numbers"):
        env.step("fast")
    # None of that stepped the environment.
    assert env.step(np.zeros(6))[4]["steps"] == 1


def test_unknown_dataset_layout_profile():
    with pytest.raises(ValueError, match=r"dataset: unknown dataset '4d' \(known: 1d, 2d, 3d, combined\)"):
        evade.ReachEnv(dataset="4d")
    with pytest.raises(ValueError, match="obs_layout: unknown layout 'fancy'"):
        evade.ReachEnv(obs_layout="fancy")
    with pytest.raises(ValueError, match="blurry"):
        evade.ReachEnv(perception="blurry")


def test_perception_profiles_are_accepted():
    ideal = evade.ReachEnv(seed=2).reset()[0]
    np.testing.assert_array_equal(evade.ReachEnv(seed=2, perception="ideal").reset()[0], ideal)
    env = evade.ReachEnv(seed=2, perception="camera")
    env.reset()
    ages = []
    for _ in range(10):
        env.step(np.zeros(6))
        ages.append(env.raw_inputs()["obstacle_age"])
    assert max(ages) > 0  # a camera's measurements age between frames
