"""evaluate: the dict equals `evade eval --json`'s content; a Python callable runs the same
protocol (the shipped policy as a callable gives the policy: report bit for bit); errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

import evade
from conftest import SHIPPED_POLICY, SOURCE_DIR, run_cli

# Run-to-run timing, not results.
TIMING_KEYS = ("wall_time_s", "steps_per_s_time")


def _results(report):
    return {k: v for k, v in report.items() if k not in TIMING_KEYS}


def _cli_report(tmp_dir, controller, *args):
    out = tmp_dir / "cli.json"
    run_cli("eval", "--controller", controller, *args, "--json", out)
    return json.loads(out.read_text())


@pytest.mark.parametrize("controller", [
    "scripted",
    "policy:" + str(SHIPPED_POLICY),
    f"policy+apf:{SHIPPED_POLICY},{SOURCE_DIR / 'models' / 'apf_combined.json'}",
])
def test_equals_evade_eval_json(tmp_dir, controller):
    cli = _cli_report(tmp_dir, controller, "--dataset", "2d", "--seeds", "2", "--episodes", "4",
                      "--seed-base", "123", "--threads", "2")
    py = evade.evaluate(controller, dataset="2d", seeds=2, episodes=4, seed_base=123, threads=2)
    assert set(py) == set(cli)
    assert _results(py) == _results(cli)
    assert len(py["episodes"]) == 8 and py["controller"] == controller


def test_options_reach_the_evaluator(tmp_dir):
    args = dict(dataset="1d", seeds=1, episodes=3, seed_base=9, threads=1)
    cli = _cli_report(tmp_dir, "scripted", "--dataset", "1d", "--seeds", "1", "--episodes", "3",
                      "--seed-base", "9", "--threads", "1", "--no-noise", "--perception", "camera",
                      "--faults", "joints-stale:2")
    py = evade.evaluate("scripted", noise=False, perception="camera", faults="joints-stale:2",
                        **args)
    assert _results(py) == _results(cli) and "faults" in py


def test_policy_object_and_callable_equal_policy_spec():
    policy = evade.Policy(SHIPPED_POLICY)
    args = dict(dataset="combined", seeds=1, episodes=6, seed_base=evade.eval_seed_base + 3)
    spec = evade.evaluate("policy:" + str(SHIPPED_POLICY), **args)
    as_object = evade.evaluate(policy, **args)
    calls = []

    def agent(obs):
        calls.append(obs.shape)
        return policy.act(obs)

    as_callable = evade.evaluate(agent, obs_layout="rich", threads=2, **args)
    assert _results(as_object) == _results(spec)
    assert as_callable["controller"] == "python:test_policy_object_and_callable_equal_policy_spec.<locals>.agent"
    for key in ("summary", "seeds", "episodes"):
        assert as_callable[key] == spec[key]
    assert len(calls) == sum(e["steps"] for e in spec["episodes"]) and calls[0] == (32,)


def test_callable_errors_surface():
    args = dict(dataset="2d", seeds=1, episodes=2, threads=2)

    class Boom(Exception):
        pass

    def raises(obs):
        raise Boom("agent failed")

    with pytest.raises(Boom, match="agent failed"):
        evade.evaluate(raises, **args)
    with pytest.raises(ValueError, match=r"controller result: shape \(5,\), expected \(6,\)"):
        evade.evaluate(lambda obs: np.zeros(5, np.float32), **args)
    with pytest.raises(ValueError, match=r"controller result\[0\]: nan is not finite"):
        evade.evaluate(lambda obs: np.full(6, np.nan), **args)
    with pytest.raises(ValueError, match="controller result: dtype object not accepted"):
        evade.evaluate(lambda obs: np.array([None] * 6), **args)


def test_bad_arguments():
    with pytest.raises(ValueError, match="unknown controller kind 'magic'"):
        evade.evaluate("magic", seeds=1, episodes=1)
    with pytest.raises(ValueError, match="seeds must be >= 1, got 0"):
        evade.evaluate("zero", seeds=0, episodes=1)
    with pytest.raises(ValueError, match="dataset: unknown dataset 'moon'"):
        evade.evaluate("zero", dataset="moon", seeds=1, episodes=1)
    with pytest.raises(ValueError, match="blurry"):
        evade.evaluate("zero", perception="blurry", seeds=1, episodes=1)
    with pytest.raises(ValueError, match="policy"):
        evade.evaluate("policy:/nonexistent.safetensors", seeds=1, episodes=1)
    with pytest.raises(TypeError, match="controller: expected a spec string"):
        evade.evaluate(42, seeds=1, episodes=1)
    # As evade eval: faults cannot enter the firmware between its policy and its supervisor.
    with pytest.raises(ValueError, match="not supported for firmware: controllers"):
        evade.evaluate("firmware:" + str(SHIPPED_POLICY) + "," + str(SOURCE_DIR / "models" /
                       "apf_combined.json"), faults="policy-nan", seeds=1, episodes=1)


def test_evaluate_shipped_policy_example():
    proc = subprocess.run(
        [sys.executable, str(SOURCE_DIR / "examples" / "python" / "evaluate_shipped_policy.py"),
         "--dataset", "2d", "--seeds", "1", "--episodes", "5"],
        capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "episode 0 of seed 1000000000" in proc.stdout
    assert "2d, 1 seeds x 5 episodes: success" in proc.stdout
