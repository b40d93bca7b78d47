"""export_actor / load_actor: a PyTorch or Stable-Baselines3 SAC actor <-> policy.safetensors."""

import json
import os

import numpy as np

from . import _evade

# Metadata an exported file may state beyond obs_layout (include/evade/model_file/policy_model.hpp).
_METADATA_KEYS = ("training_config", "git_commit", "obs_norm_eps", "obs_clip")


def _as_numpy(name, value):
    if hasattr(value, "detach") and hasattr(value, "cpu"):  # a torch tensor
        value = value.detach().cpu().numpy()
    if not isinstance(value, np.ndarray):
        raise ValueError(f"tensor '{name}': expected a numpy array or torch tensor, got "
                         f"{type(value).__name__}")
    return value


def _rms_part(obs_rms, key):
    value = obs_rms[key] if isinstance(obs_rms, dict) else getattr(obs_rms, key)
    # VecNormalize keeps its statistics in float64; the model file holds them in float32.
    return np.asarray(_as_numpy("obs_rms." + key, value), dtype=np.float32)


def export_actor(tensors, path, obs_layout="rich", obs_rms=None, metadata=None):
    """Writes `tensors` (name -> float32 numpy array or torch tensor, SB3 SAC actor names:
    latent_pi.{0,2,...}.weight/bias, mu.weight/bias, log_std.weight/bias, optional
    obs_rms.mean/var) as an evade policy.safetensors at `path`, atomically.

    obs_rms: optional observation statistics, a dict or an object (SB3 RunningMeanStd) with
    mean and var (float64 is rounded to float32). metadata: optional training_config (dict or
    JSON text), git_commit, obs_norm_eps, obs_clip. The file is checked by the same reader as
    every model file: a wrong name, shape, dtype or value raises ValueError with its message and
    nothing is written.
    """
    arrays = {str(k): _as_numpy(str(k), v) for k, v in dict(tensors).items()}
    if obs_rms is not None:
        if "obs_rms.mean" in arrays or "obs_rms.var" in arrays:
            raise ValueError("obs_rms: given twice (as an argument and as tensors obs_rms.*)")
        arrays["obs_rms.mean"] = _rms_part(obs_rms, "mean")
        arrays["obs_rms.var"] = _rms_part(obs_rms, "var")
    meta = {"obs_layout": str(obs_layout)}
    for key, value in (metadata or {}).items():
        if key not in _METADATA_KEYS:
            raise ValueError(f"metadata: unknown key '{key}' (known: {', '.join(_METADATA_KEYS)})")
        if key == "training_config" and not isinstance(value, str):
            value = json.dumps(value, sort_keys=True)
        meta[key] = value if isinstance(value, str) else repr(value)
    _evade.write_actor(arrays, meta, os.fspath(path))


def load_actor(path):
    """The tensors of an evade model file (checked as `policy:` checks it) under their SB3 names,
    as float32 numpy arrays; export_actor(load_actor(p), q, ...) round-trips."""
    return _evade.read_actor(os.fspath(path))
