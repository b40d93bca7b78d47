"""Interop round trip with PyTorch: a torch SAC actor -> export_actor -> evade.Policy, the
generated code (compiled and run here) and `evade eval` give the torch actions within 1e-5; the
SAC example trains on VecEnv, exports and evaluates with `evade eval` (about 40 s)."""

import json
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest
import torch
import torch.nn as nn

import evade
from conftest import BIN_DIR, SOURCE_DIR, run_cli
from golden import read_golden

sys.path.insert(0, str(SOURCE_DIR / "examples" / "python"))
from sac_torch import Actor  # noqa: E402  the example's SB3-layout actor


def _torch_actor(obs_dim=32, hidden=(64, 32), seed=0):
    torch.manual_seed(seed)
    actor = Actor(obs_dim, list(hidden))
    mean = torch.linspace(-0.5, 0.5, obs_dim, dtype=torch.float64)
    var = torch.linspace(0.2, 3.0, obs_dim, dtype=torch.float64)
    return actor, mean, var


def _torch_actions(actor, mean, var, obs):
    """SB3 VecNormalize + actor, deterministic: tanh(mu(latent_pi(clip((o - m) / sqrt(v + eps)))))."""
    o = torch.from_numpy(np.asarray(obs, np.float64))
    z = ((o - mean) / torch.sqrt(var + 1e-8)).clamp(-10, 10).float()
    with torch.no_grad():
        return actor.deterministic(z).numpy()


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("torch")
    actor, mean, var = _torch_actor()
    path = out / "torch_actor.safetensors"
    evade.export_actor(actor.state_dict(), path, obs_layout="rich",
                       obs_rms={"mean": mean.numpy(), "var": var.numpy()})
    return out, path, (actor, mean, var)


def test_policy_act_matches_torch(exported):
    _, path, torch_model = exported
    obs = np.random.default_rng(0).normal(0, 1.5, (256, 32)).astype(np.float32)
    got = evade.Policy(path).act(obs)
    np.testing.assert_allclose(got, _torch_actions(*torch_model, obs), atol=1e-5, rtol=0)
    loaded = evade.load_actor(path)
    for name, value in torch_model[0].state_dict().items():
        np.testing.assert_array_equal(loaded[name], value.numpy())


def test_generated_code_matches_torch(exported):
    out, path, torch_model = exported
    gen = out / "gen"
    gen.mkdir(exist_ok=True)
    evade.codegen(path, "torch_actor", gen)
    golden = read_golden(gen / "torch_actor_golden.hpp")
    obs, actions = golden["kPolicyObs"], golden["kPolicyAction"]
    finite = np.all(np.isfinite(obs), axis=1)
    np.testing.assert_allclose(actions[finite], _torch_actions(*torch_model, obs[finite]),
                               atol=1e-5, rtol=0)
    # The compiled generated code reproduces those golden actions bit for bit.
    compiler = shutil.which("c++") or shutil.which("g++")
    main = gen / "main.cpp"
    main.write_text('#include <cstdio>\n#include "torch_actor_golden.hpp"\n'
                    "int main() { auto r = torch_actor::golden::check_all();\n"
                    '  std::printf("%d %d\\n", r.compared, r.mismatches); return r.mismatches; }\n')
    exe = gen / "check"
    subprocess.run([compiler, "-std=c++17", "-O1", "-ffp-contract=off", "-I", str(gen), "-I",
                    str(SOURCE_DIR / "runtime" / "include"), str(main), str(gen / "torch_actor.cpp"),
                    "-o", str(exe)], check=True, capture_output=True, timeout=300)
    compared, mismatches = map(int, subprocess.run([str(exe)], capture_output=True, text=True,
                                                   check=False).stdout.split())
    assert compared > 0 and mismatches == 0


def test_evade_eval_runs_the_exported_actor(exported, tmp_dir):
    _, path, torch_model = exported
    report = tmp_dir / "eval.json"
    run_cli("eval", "--controller", f"policy:{path}", "--dataset", "2d", "--seeds", "1",
            "--episodes", "3", "--json", report)
    cli = json.loads(report.read_text())
    py = evade.evaluate(f"policy:{path}", dataset="2d", seeds=1, episodes=3)
    assert cli["episodes"] == py["episodes"]
    # The torch actor as a Python controller runs the same protocol.
    torch_report = evade.evaluate(lambda o: _torch_actions(*torch_model, o), dataset="2d",
                                  seeds=1, episodes=3, threads=1)
    assert len(torch_report["episodes"]) == 3


def test_sac_example_trains_exports_and_evaluates(tmp_dir):
    env = dict(os.environ)
    proc = subprocess.run(
        [sys.executable, str(SOURCE_DIR / "examples" / "python" / "sac_torch.py"), "--out",
         str(tmp_dir), "--seconds", "35", "--eval-episodes", "4", "--evade",
         str(BIN_DIR / "evade")], capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    assert "updates" in proc.stdout and "$ " in proc.stdout  # trained, then ran `evade eval`
    gap = float(proc.stdout.split("action difference on")[1].split(":")[1].split()[0])
    assert gap <= 1e-5
    report = json.loads((tmp_dir / "eval.json").read_text())
    assert len(report["episodes"]) == 4
    assert evade.Policy(tmp_dir / "policy.safetensors").obs_layout == "rich"
