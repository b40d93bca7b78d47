"""The `evade` binary as a subprocess: where it is, `evade train --check`, `evade eval`.

The C++ is the truth: configs are validated by `evade train --check` (the trainer's own parser,
so every key and range it accepts is accepted here and nothing else), and validation success is
what `evade eval --json` reports. Children get SIGTERM when the worker dies (prctl
PR_SET_PDEATHSIG), so a kill -9 of a worker does not leave an orphan trainer running: the trainer
writes a checkpoint and stops, and the retried trial resumes from it.
"""

import ctypes
import json
import os
import shutil
import signal
import subprocess
import tempfile

from .errors import SweepError

# Validation seeds (docs/sac.md, scripts/validate_snapshots.py): from 500,000,000; training
# configs use seeds below it, the held-out evaluation starts at 1,000,000,000 (benchmark.md).
VALIDATION_SEED_BASE = 500_000_000
EVAL_SEED_BASE = 1_000_000_000

_PR_SET_PDEATHSIG = 1


def find_evade(explicit=None):
    """The evade binary: --evade, else $EVADE_BIN, else the build tree beside this package, else
    build/bin/evade of the source tree, else `evade` on PATH."""
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = []
    if explicit:
        if not (os.path.isfile(explicit) and os.access(explicit, os.X_OK)):
            raise SweepError(f"--evade '{explicit}': not an executable file")
        return os.path.abspath(explicit)
    env = os.environ.get("EVADE_BIN")
    if env:
        if not (os.path.isfile(env) and os.access(env, os.X_OK)):
            raise SweepError(f"EVADE_BIN '{env}': not an executable file")
        return os.path.abspath(env)
    # BUILD/python/evade/sweep -> BUILD/bin/evade; SRC/python/evade/sweep -> SRC/build/bin/evade
    top = os.path.dirname(os.path.dirname(os.path.dirname(here)))
    candidates += [os.path.join(top, "bin", "evade"), os.path.join(top, "build", "bin", "evade")]
    for c in candidates:
        if os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    on_path = shutil.which("evade")
    if on_path:
        return on_path
    raise SweepError("no evade binary found (looked at " + ", ".join(candidates) +
                     " and PATH): give --evade PATH or set EVADE_BIN")


def _die_with_parent():
    # Runs in the child between fork and exec.
    libc = ctypes.CDLL(None, use_errno=True)
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)


def popen(cmd, **kwargs):
    """subprocess.Popen whose child gets SIGTERM when this process dies."""
    return subprocess.Popen(cmd, preexec_fn=_die_with_parent, **kwargs)


def run(cmd, what, cwd=None):
    """Runs cmd to completion; SweepError with its stderr tail when it fails."""
    p = popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd)
    out, err = p.communicate()
    if p.returncode != 0:
        tail = "\n".join(err.strip().splitlines()[-5:])
        raise SweepError(f"{what}: `{' '.join(cmd)}` exited {p.returncode}: {tail}")
    return out


def check_config(evade, config, cwd=None):
    """The full config (defaults filled) that `evade train` makes of the dict config, or None and
    the trainer's message when it refuses it."""
    with tempfile.TemporaryDirectory(prefix="evade_sweep_check_") as tmp:
        path = os.path.join(tmp, "config.json")
        with open(path, "w") as f:
            json.dump(config, f)
        p = subprocess.run([evade, "train", "--check", "--config", path], cwd=cwd,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        msg = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else f"exit {p.returncode}"
        # "evade: error: /tmp/.../config.json: 'key': what" -> "'key': what"
        if path in msg:
            msg = msg.split(path, 1)[1].lstrip(": ")
        elif "unrecognized" in msg or "--check" in msg:
            raise SweepError(f"'{evade}' does not know `evade train --check` (rebuild it): {msg}")
        return None, msg
    return json.loads(p.stdout), None


def eval_summary(evade, policy, dataset, seeds, episodes, seed_base, threads, cwd=None):
    """`evade eval --json` of policy (a .safetensors file) on one dataset: (summary, the JSON's
    benchmark_version)."""
    with tempfile.TemporaryDirectory(prefix="evade_sweep_eval_") as tmp:
        out = os.path.join(tmp, "eval.json")
        run([evade, "eval", "--controller", "policy:" + policy, "--dataset", dataset,
             "--seeds", str(seeds), "--episodes", str(episodes), "--seed-base", str(seed_base),
             "--threads", str(threads), "--json", out], f"evaluation of {policy}", cwd=cwd)
        with open(out) as f:
            j = json.load(f)
    return j["summary"], j.get("benchmark_version")


def evaluate(evade, policy, validation, threads, cwd=None):
    """(success %, collision %) of policy on the validation seeds of `validation` (a dict with
    dataset, seeds, episodes, seed_base), by `evade eval --json`."""
    s, _ = eval_summary(evade, policy, validation["dataset"], validation["seeds"],
                        validation["episodes"], validation["seed_base"], threads, cwd=cwd)
    return s["success"]["mean"], s["collision"]["mean"]
