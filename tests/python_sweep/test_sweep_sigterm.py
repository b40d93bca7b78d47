"""SIGTERM to a worker in the middle of a trial (what Slurm sends at a job's time limit): the
worker stops its trainer, which writes a checkpoint, and exits 143 without finishing the trial;
the trial stays RUNNING until its heartbeat goes stale, and a worker started later retries it,
resuming the run from that checkpoint. SQLite."""

import os
import signal
import subprocess
import sys

from conftest import HERE, SOURCE, wait_for

TINY = os.path.join(HERE, "tiny_space.json")


def test_sigterm_leaves_the_trial_to_the_heartbeat(sweep_main, sweep_env, scratch):
    import optuna
    from optuna.trial import TrialState

    db = os.path.join(scratch, "sigterm.db")
    runs = os.path.join(scratch, "sigterm_runs")
    r = sweep_main("create", "--study", "s", "--storage", db, "--space", TINY, "--runs-dir", runs,
                   "--workdir", SOURCE, "--heartbeat-interval", 1, "--grace-period", 3)
    assert r.returncode == 0, r.stderr
    cmd = [sys.executable, "-m", "evade.sweep", "worker", "--study", "s", "--storage", db,
           "--threads", "1", "--poll", "0.2"]
    study = optuna.load_study(study_name="s", storage=f"sqlite:///{db}")

    def first_validated():
        for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            if t.intermediate_values:
                return t
        return None

    with open(os.path.join(scratch, "sigterm_worker0.log"), "w") as log:
        w = subprocess.Popen(cmd + ["--worker-index", "0"], env=sweep_env, cwd=SOURCE,
                             stdout=log, stderr=subprocess.STDOUT)
        try:
            stopped = wait_for(first_validated, 90, "the first validated snapshot")
            w.send_signal(signal.SIGTERM)
            assert w.wait(timeout=60) == 143
        finally:
            if w.poll() is None:
                w.kill()
                w.wait()
    run_dir = stopped.user_attrs["run_dir"]
    with open(os.path.join(run_dir, "train.log")) as f:
        assert "steps" in f.read()
    assert os.path.exists(os.path.join(run_dir, "checkpoint.bin"))
    assert study.trials[stopped.number].state == TrialState.RUNNING  # not told: the heartbeat's

    r = subprocess.run(cmd + ["--worker-index", "1"], env=sweep_env, cwd=SOURCE,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=240)
    assert r.returncode == 0, r.stdout
    trials = study.get_trials(deepcopy=False)
    states = [t.state for t in trials]
    assert states.count(TrialState.COMPLETE) == 4 and states.count(TrialState.FAIL) == 1, states
    assert trials[stopped.number].state == TrialState.FAIL
    (retry,) = [t for t in trials if t.system_attrs.get("failed_trial") == stopped.number]
    assert retry.state == TrialState.COMPLETE and retry.user_attrs["resumed"] is True
    assert retry.user_attrs["run_dir"] == run_dir and retry.params == stopped.params
    assert retry.user_attrs["metrics"]["steps"] == 24000
