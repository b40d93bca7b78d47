"""Two workers at once on the tiny space, one killed with SIGKILL in the middle of a trial: its
trial is failed by heartbeat and retried (resuming the run from its checkpoint) by the other
worker; every configuration x seed finishes exactly once; the records and the report agree.
Run against SQLite and against a throw-away PostgreSQL server."""

import json
import os
import signal
import subprocess
import sys

from conftest import HERE, SOURCE, wait_for

TINY = os.path.join(HERE, "tiny_space.json")


def _children(pid):
    out = set()
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/children") as f:
            out |= {int(c) for c in f.read().split()}
    return out


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def _run_study(url, sweep, sweep_env, scratch, name):
    import optuna
    from optuna.trial import TrialState

    runs = os.path.join(scratch, name)
    r = sweep("create", "--study", name, "--storage", url, "--space", TINY, "--runs-dir", runs,
              "--workdir", SOURCE, "--heartbeat-interval", 1, "--grace-period", 3)
    assert r.returncode == 0, r.stderr
    logs = [open(os.path.join(scratch, f"{name}_worker{i}.log"), "w") for i in range(2)]
    workers = [subprocess.Popen([sys.executable, "-m", "evade.sweep", "worker", "--study", name,
                                 "--storage", url, "--threads", "1", "--worker-index", str(i),
                                 "--poll", "0.2"], env=sweep_env, cwd=SOURCE, stdout=logs[i],
                                stderr=subprocess.STDOUT) for i in range(2)]
    victim, survivor = workers
    study = optuna.load_study(study_name=name, storage=url if "://" in url else
                              f"sqlite:///{url}")
    tag = f":{victim.pid}"

    def victim_mid_trial():
        # the victim's running trial, once its first snapshot has been validated
        for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
            if t.user_attrs.get("worker", "").endswith(tag) and t.intermediate_values:
                return t
        return None

    try:
        killed = wait_for(victim_mid_trial, 90, "the victim's first validated snapshot")
        trainers = _children(victim.pid)
        victim.send_signal(signal.SIGKILL)
        victim.wait()
        # its trainer got SIGTERM from the kernel (PR_SET_PDEATHSIG): checkpoint, then exit
        wait_for(lambda: not any(_alive(p) for p in trainers), 30, "the orphaned trainer to stop")
        assert survivor.wait(timeout=240) == 0
    finally:
        for w in workers:
            if w.poll() is None:
                w.kill()
                w.wait()
        for f in logs:
            f.close()
    with open(os.path.join(scratch, f"{name}_worker1.log")) as f:
        survivor_log = f.read()

    trials = study.get_trials(deepcopy=False)
    by_state = {}
    for t in trials:
        by_state.setdefault(t.state, []).append(t)
    complete = by_state.get(TrialState.COMPLETE, [])
    failed = by_state.get(TrialState.FAIL, [])
    assert len(complete) == 4, (by_state, survivor_log)
    assert [t.number for t in failed] == [killed.number], survivor_log
    assert not by_state.get(TrialState.RUNNING) and not by_state.get(TrialState.WAITING)
    # the retry: the killed trial's parameters, seed and run directory, resumed from its checkpoint
    retry = [t for t in complete if t.system_attrs.get("failed_trial") == killed.number]
    assert len(retry) == 1, survivor_log
    retry = retry[0]
    assert retry.params == killed.params
    assert retry.user_attrs["seed"] == killed.user_attrs["seed"]
    assert retry.user_attrs["run_dir"] == killed.user_attrs["run_dir"]
    assert retry.user_attrs["resumed"] is True
    assert retry.user_attrs["retry_of"] == killed.number
    with open(os.path.join(retry.user_attrs["run_dir"], "train.log")) as f:
        assert "resume:" in f.read()
    # every configuration x seed exactly once among the finished trials
    pairs = sorted((t.user_attrs["config_id"], t.user_attrs["seed"]) for t in complete)
    assert len(set(pairs)) == 4 and sorted({s for _, s in pairs}) == [7, 8], pairs
    assert len({t.user_attrs["run_dir"] for t in complete}) == 4
    for t in complete:
        ua = t.user_attrs
        snaps = ua["snapshots"]
        assert [s["step"] for s in snaps if s["step"] % 8000 == 0] == [8000, 16000, 24000], snaps
        assert os.path.isfile(ua["best_snapshot"])
        best = min(snaps, key=lambda s: (-s["success"], s["collision"], -s["step"]))
        assert ua["best_snapshot"] == best["path"] and t.value == best["success"]
        assert ua["metrics"]["steps"] == 24000
        assert {int(k) for k in t.intermediate_values} == {s["step"] for s in snaps}
        with open(os.path.join(ua["run_dir"], "config.json")) as f:
            cfg = json.load(f)
        assert cfg["seed"] == ua["seed"] and cfg["total_steps"] == 24000
        assert cfg["hidden"] == json.loads(t.params["hidden"])
        assert abs(cfg["lr"] - t.params["lr"]) < 1e-12

    # the report
    rep_json = os.path.join(scratch, f"{name}_report.json")
    rep_png = os.path.join(scratch, f"{name}_report.png")
    r = sweep("report", "--study", name, "--storage", url, "--json", rep_json, "--plot", rep_png)
    assert r.returncode == 0, r.stderr
    with open(rep_json) as f:
        rep = json.load(f)
    assert rep["counts"] == {"complete": 4, "retried": 1}, rep["counts"]
    row = {x["number"]: x for x in rep["trials"]}
    assert row[killed.number]["retried_by"] == retry.number
    assert row[retry.number]["retry_of"] == killed.number
    assert len(rep["configurations"]) == 2
    for g in rep["configurations"]:
        assert g["n"] == 2 and sorted(g["seeds"]) == [7, 8]
        xs = [row[n]["best"]["success"] for n in g["trials"]]
        assert abs(g["best_success_mean"] - sum(xs) / 2) < 1e-9
        assert abs(g["best_success_std"] - abs(xs[0] - xs[1]) / 2 ** 0.5) < 1e-9
    assert rep["best_trials"] == [study.best_trial.number]
    assert f"#{killed.number} " in r.stdout and "retried" in r.stdout
    with open(rep_png, "rb") as f:
        assert f.read(4) == b"\x89PNG"


def test_sqlite(sweep, sweep_env, scratch):
    _run_study(os.path.join(scratch, "sweeps.db"), sweep, sweep_env, scratch, "kill_sqlite")


def test_postgresql(sweep, sweep_env, scratch, postgres_url):
    _run_study(postgres_url, sweep, sweep_env, scratch, "kill_postgresql")
