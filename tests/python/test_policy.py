"""Policy: bit-identity of act() and controller() with the reference evaluator's golden vectors
(what generated code must reproduce), metadata, broken model files."""

import numpy as np
import pytest

import evade
from conftest import SHIPPED_POLICY
from golden import read_golden


@pytest.fixture(scope="module")
def shipped_golden(tmp_path_factory):
    out = tmp_path_factory.mktemp("golden")
    evade.codegen(SHIPPED_POLICY, "shipped", out)
    return read_golden(out / "shipped_golden.hpp")


def _bits(a):
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def test_act_is_bit_identical_to_the_reference(shipped_golden):
    policy = evade.Policy(SHIPPED_POLICY)
    obs, expected = shipped_golden["kPolicyObs"], shipped_golden["kPolicyAction"]
    batch = policy.act(obs)
    assert batch.shape == expected.shape and batch.dtype == np.float32
    np.testing.assert_array_equal(_bits(batch), _bits(expected))
    for row, want in zip(obs, expected):  # single observations give the same bits
        np.testing.assert_array_equal(_bits(policy.act(row)), _bits(want))


def test_fma_policy_is_bit_identical_to_fma_code(tmp_dir):
    evade.codegen(SHIPPED_POLICY, "fma", tmp_dir, arithmetic="fma")
    golden = read_golden(tmp_dir / "fma_golden.hpp")
    policy = evade.Policy(SHIPPED_POLICY, arithmetic="fma")
    assert policy.arithmetic == "fma"
    np.testing.assert_array_equal(_bits(policy.act(golden["kPolicyObs"])),
                                  _bits(golden["kPolicyAction"]))
    with pytest.raises(ValueError, match="arithmetic: 'fast': must be strict or fma"):
        evade.Policy(SHIPPED_POLICY, arithmetic="fast")


def test_controller_steps_like_generated_controller_step(shipped_golden):
    controller = evade.Policy(SHIPPED_POLICY).controller()
    controller.reset()
    for raw, want in zip(shipped_golden["kStepInputs"], shipped_golden["kStepQdot"]):
        qdot = controller.step(raw[0:6], raw[6:9], raw[9:12], raw[12], raw[13],
                               int(raw[14:15].view(np.uint32)[0]))
        np.testing.assert_array_equal(_bits(qdot), _bits(want))


def test_controller_on_env_inputs_matches_act():
    policy = evade.Policy(SHIPPED_POLICY)
    controller = policy.controller()
    env = evade.ReachEnv(obs_layout=policy.obs_layout, seed=3)
    obs, _ = env.reset()
    scale = np.float32(evade.action_scale)
    for _ in range(30):
        raw = env.raw_inputs()
        qdot = controller.step(raw["q"], raw["target"], raw["obstacle_centre"],
                               raw["obstacle_radius"])
        np.testing.assert_array_equal(controller.observation, obs)
        action = policy.act(obs)
        np.testing.assert_array_equal(_bits(qdot), _bits(action * scale))
        obs, *_ = env.step(action)


def test_metadata():
    meta = evade.Policy(SHIPPED_POLICY).metadata
    assert meta["obs_layout"] == "rich" and meta["obs_dim"] == 32 and meta["act_dim"] == 6
    assert meta["hidden"] == [512, 256] and meta["activation"] == "relu"
    assert meta["content_hash"].startswith("sha256:") and meta["has_obs_norm"]
    assert meta["action_scale"] == pytest.approx(np.pi)


def test_bad_observations():
    policy = evade.Policy(SHIPPED_POLICY)
    with pytest.raises(ValueError, match=r"obs: shape \(20,\), expected \(32,\) or \(N, 32\)"):
        policy.act(np.zeros(20, np.float32))
    with pytest.raises(ValueError, match="obs: dtype int32 not accepted"):
        policy.act(np.zeros(32, np.int32))
    # A NaN observation gives NaN actions, as the reference evaluator's contract says.
    assert np.all(np.isnan(policy.act(np.full(32, np.nan, np.float32))))


def test_broken_model_files(tmp_dir):
    missing = tmp_dir / "missing.safetensors"
    with pytest.raises(RuntimeError, match="missing.safetensors"):
        evade.Policy(missing)
    truncated = tmp_dir / "truncated.safetensors"
    truncated.write_bytes(SHIPPED_POLICY.read_bytes()[:1000])
    with pytest.raises(RuntimeError, match="truncated.safetensors: "):
        evade.Policy(truncated)
    garbage = tmp_dir / "garbage.safetensors"
    garbage.write_bytes(b"\xff" * 64)
    with pytest.raises(RuntimeError, match="garbage.safetensors: header"):
        evade.Policy(garbage)
