"""export_actor / load_actor without torch: round trip, and every refusal names what is wrong."""

import numpy as np
import pytest

import evade
from conftest import SHIPPED_POLICY


def _small_actor(obs_dim=20, hidden=(8, 4), seed=0):
    rng = np.random.default_rng(seed)
    t, last = {}, obs_dim
    for k, width in enumerate(hidden):
        t[f"latent_pi.{2 * k}.weight"] = rng.normal(0, 0.3, (width, last)).astype(np.float32)
        t[f"latent_pi.{2 * k}.bias"] = rng.normal(0, 0.1, width).astype(np.float32)
        last = width
    for head in ("mu", "log_std"):
        t[f"{head}.weight"] = rng.normal(0, 0.3, (6, last)).astype(np.float32)
        t[f"{head}.bias"] = rng.normal(0, 0.1, 6).astype(np.float32)
    return t


def test_round_trip_of_the_shipped_policy(tmp_dir):
    tensors = evade.load_actor(SHIPPED_POLICY)
    assert {"latent_pi.0.weight", "latent_pi.2.weight", "mu.weight", "log_std.bias",
            "obs_rms.mean", "obs_rms.var"} <= set(tensors)
    assert tensors["latent_pi.0.weight"].shape == (512, 32)
    assert all(v.dtype == np.float32 for v in tensors.values())
    meta = evade.Policy(SHIPPED_POLICY).metadata
    out = tmp_dir / "copy.safetensors"
    evade.export_actor(tensors, out, obs_layout="rich",
                       metadata={"training_config": meta["training_config"],
                                 "git_commit": meta["git_commit"]})
    obs = np.random.default_rng(1).normal(0, 1, (64, 32)).astype(np.float32)
    a, b = evade.Policy(SHIPPED_POLICY).act(obs), evade.Policy(out).act(obs)
    np.testing.assert_array_equal(a.view(np.uint32), b.view(np.uint32))
    assert evade.Policy(out).metadata["content_hash"] == meta["content_hash"]


def test_obs_rms_argument(tmp_dir):
    tensors = _small_actor()

    class RunningMeanStd:  # as SB3's VecNormalize keeps it: float64
        mean = np.linspace(-1, 1, 20)
        var = np.linspace(0.5, 2, 20)

    out = tmp_dir / "norm.safetensors"
    evade.export_actor(tensors, out, obs_layout="paper", obs_rms=RunningMeanStd(),
                       metadata={"obs_clip": 5.0})
    meta = evade.Policy(out).metadata
    assert meta["has_obs_norm"] and meta["obs_clip"] == 5.0 and meta["obs_layout"] == "paper"
    back = evade.load_actor(out)
    np.testing.assert_array_equal(back["obs_rms.mean"], RunningMeanStd.mean.astype(np.float32))
    for name, value in tensors.items():
        np.testing.assert_array_equal(back[name], value)


def test_refusals_name_what_is_wrong(tmp_dir):
    out = tmp_dir / "bad.safetensors"
    good = _small_actor()
    wrong_name = dict(good)
    wrong_name["latent_pi.1.weight"] = wrong_name.pop("latent_pi.2.weight")
    with pytest.raises(ValueError, match="latent_pi"):
        evade.export_actor(wrong_name, out, obs_layout="paper")
    extra = dict(good, **{"critic.weight": np.zeros((1, 1), np.float32)})
    with pytest.raises(ValueError, match="critic.weight"):
        evade.export_actor(extra, out, obs_layout="paper")
    wrong_shape = dict(good, **{"mu.weight": np.zeros((6, 5), np.float32)})
    with pytest.raises(ValueError, match="mu.weight"):
        evade.export_actor(wrong_shape, out, obs_layout="paper")
    wrong_dtype = dict(good, **{"mu.bias": np.zeros(6, np.float64)})
    with pytest.raises(ValueError, match="tensor 'mu.bias': expected a float32 array, got dtype float64"):
        evade.export_actor(wrong_dtype, out, obs_layout="paper")
    with pytest.raises(ValueError, match="tensor 'mu.bias': expected a numpy array or torch tensor"):
        evade.export_actor(dict(good, **{"mu.bias": [0.0] * 6}), out, obs_layout="paper")
    with pytest.raises(ValueError, match="rich"):  # a 20-input network is not the rich layout
        evade.export_actor(good, out, obs_layout="rich")
    with pytest.raises(ValueError, match="obs_layout"):
        evade.export_actor(good, out, obs_layout="fancy")
    nan = dict(good, **{"mu.bias": np.full(6, np.nan, np.float32)})
    with pytest.raises(ValueError, match="mu.bias"):
        evade.export_actor(nan, out, obs_layout="paper")
    with pytest.raises(ValueError, match="metadata: unknown key 'learning_rate'"):
        evade.export_actor(good, out, obs_layout="paper", metadata={"learning_rate": 3e-4})
    assert not out.exists()  # nothing written by any refusal


def test_load_actor_refuses_broken_files(tmp_dir):
    bad = tmp_dir / "broken.safetensors"
    bad.write_bytes(b"\x08\x00\x00\x00\x00\x00\x00\x00{}      ")
    with pytest.raises(RuntimeError, match="broken.safetensors"):
        evade.load_actor(bad)
