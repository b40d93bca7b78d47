"""The other objectives on one worker and SQLite: time to the threshold with the trainer stopped
there (stop_at_threshold), and two objectives (success, collision) with the seed as a
categorical parameter, the report's Pareto front and the held-out figures (heldout). Workers run as processes; create and
report in this process (sweep_main), to save interpreter starts."""

import json
import os
import subprocess

from conftest import HERE, SOURCE

TINY = os.path.join(HERE, "tiny_space.json")


def _space(tmp_path, **changes):
    with open(TINY) as f:
        space = json.load(f)
    space["base_config"] = os.path.join(HERE, space["base_config"])
    space.update(changes)
    p = tmp_path / "space.json"
    p.write_text(json.dumps(space))
    return str(p)


def _study(db, name):
    import optuna

    return optuna.load_study(study_name=name, storage=f"sqlite:///{db}")


def test_time_to_threshold_stops_the_trainer(sweep, sweep_main, tmp_path):
    # threshold 0: the first snapshot (8,000 steps) reaches it, so the trainer is stopped there
    space = _space(tmp_path, objectives=["time_to_threshold"], threshold=0,
                   stop_at_threshold=True, seeds={"choices": [7]}, trials=1,
                   params={"lr": {"type": "float", "low": 1e-4, "high": 1e-3, "log": True}})
    db = tmp_path / "db"
    assert sweep_main("create", "--study", "t", "--storage", db, "--space", space, "--runs-dir",
                 tmp_path / "runs", "--workdir", SOURCE).returncode == 0
    r = sweep("worker", "--study", "t", "--storage", db, "--threads", 1, "--poll", 0.2,
              timeout=240)
    assert r.returncode == 0, r.stderr
    assert "stopping the trainer (stop_at_threshold)" in r.stderr
    (t,) = _study(db, "t").trials
    ua = t.user_attrs
    assert t.state.name == "COMPLETE" and ua["seed"] == 7 and t.params["seed"] == 7
    assert ua["steps_to_threshold"] == 8000
    assert t.value == ua["time_to_threshold_s"] == ua["snapshots"][0]["wall_s"]
    assert ua["metrics"]["steps"] < 24000  # stopped, not trained to the end
    r = sweep_main("report", "--study", "t", "--storage", db)
    assert r.returncode == 0 and "objectives time_to_threshold" in r.stdout, r.stdout + r.stderr


def test_two_objectives(sweep, sweep_main, tmp_path):
    space = _space(tmp_path, objectives=["success", "collision"], seeds={"choices": [7, 8]},
                   trials=2, sampler={"name": "random", "seed": 3},
                   overrides={"total_steps": 4000, "num_envs": 2, "buffer_size": 5000,
                              "learning_starts": 500, "batch_size": 32,
                              "checkpoint_every": 2000, "log_every": 1000, "threads": 1})
    db = tmp_path / "db"
    assert sweep_main("create", "--study", "m", "--storage", db, "--space", space, "--runs-dir",
                 tmp_path / "runs", "--workdir", SOURCE).returncode == 0
    r = sweep("worker", "--study", "m", "--storage", db, "--threads", 1, "--poll", 0.2,
              timeout=240)
    assert r.returncode == 0, r.stderr
    study = _study(db, "m")
    assert [t.state.name for t in study.trials] == ["COMPLETE", "COMPLETE"]
    for t in study.trials:
        best = t.user_attrs["best"]
        assert t.values == [best["success"], best["collision"]]
        assert t.user_attrs["seed"] == t.params["seed"] in (7, 8)
        assert t.intermediate_values == {}  # multi-objective trials report none
    rep_json = tmp_path / "rep.json"
    r = sweep_main("report", "--study", "m", "--storage", db, "--json", rep_json, "--plot",
              tmp_path / "rep.png")
    assert r.returncode == 0 and "Pareto-optimal trials" in r.stdout, r.stdout + r.stderr
    rep = json.loads(rep_json.read_text())
    assert sorted(rep["best_trials"]) == sorted(t.number for t in study.best_trials)
    assert (tmp_path / "rep.png").read_bytes()[:4] == b"\x89PNG"

    # held-out figures of both trials' best snapshots: the same numbers as `evade eval` by hand
    held = tmp_path / "heldout.json"
    r = sweep_main("heldout", "--study", "m", "--storage", db, "--datasets", "1d,combined",
                   "--seeds", 2, "--episodes", 5, "--threads", 1, "--json", held)
    assert r.returncode == 0, r.stdout + r.stderr
    rep = json.loads(held.read_text())
    assert rep["protocol"] == {"seeds": 2, "episodes": 5, "seed_base": 1000000000}
    assert sorted(x["trial"] for x in rep["trials"]) == [t.number for t in study.trials]
    t0 = rep["trials"][0]
    by_hand = tmp_path / "by_hand.json"
    e = subprocess.run([os.environ["EVADE_BIN"], "eval", "--controller",
                        "policy:" + t0["best_snapshot"], "--dataset", "combined", "--seeds", "2",
                        "--episodes", "5", "--seed-base", "1000000000", "--threads", "1",
                        "--json", str(by_hand)], capture_output=True, text=True)
    assert e.returncode == 0, e.stderr
    s = json.loads(by_hand.read_text())["summary"]
    assert t0["heldout"]["combined"]["success"] == s["success"]["mean"]
    assert t0["heldout"]["combined"]["collision"] == s["collision"]["mean"]
    xs = [x["heldout"]["1d"]["success"] for x in rep["trials"]]
    assert abs(rep["summary"]["1d"]["success_mean"] - sum(xs) / 2) < 1e-9
    assert rep["summary"]["1d"]["n"] == 2
    # bad input: an unknown dataset; a best snapshot that is gone (no file written)
    r = sweep_main("heldout", "--study", "m", "--storage", db, "--datasets", "1d,4d")
    assert r.returncode == 2 and "--datasets '1d,4d'" in r.stderr, r.stderr
    os.rename(t0["best_snapshot"], t0["best_snapshot"] + ".moved")
    gone = tmp_path / "gone.json"
    r = sweep_main("heldout", "--study", "m", "--storage", db, "--datasets", "1d", "--seeds", 1,
                   "--episodes", 1, "--threads", 1, "--json", gone)
    assert r.returncode == 2 and t0["best_snapshot"] in r.stderr and "not found" in r.stderr
    assert not gone.exists()
