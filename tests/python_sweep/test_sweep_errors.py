"""Bad input to `python3 -m evade.sweep`: exit 2 and a message naming what is wrong.

The command line itself runs as a subprocess in the first test; the others call its main() in
this process (sweep_main), which saves an interpreter start and Optuna's import per call."""

import json
import os

from conftest import HERE, free_port

TINY = os.path.join(HERE, "tiny_space.json")


def tiny(**changes):
    with open(TINY) as f:
        space = json.load(f)
    space["base_config"] = os.path.join(HERE, space["base_config"])
    for k, v in changes.items():
        space[k] = v
    return space


def write(tmp_path, name, obj):
    p = tmp_path / name
    p.write_text(obj if isinstance(obj, str) else json.dumps(obj))
    return str(p)


def assert_error(r, *words):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert r.stderr.startswith("evade.sweep: error: "), r.stderr
    for w in words:
        assert w in r.stderr, (w, r.stderr)


def test_malformed_space_file(sweep, tmp_path):
    bad = write(tmp_path, "bad.json", '{"base_config": "x.json", ')
    assert_error(sweep("create", "--study", "s", "--storage", tmp_path / "db", "--space", bad),
                 bad, "invalid JSON")
    assert not (tmp_path / "db").exists()  # nothing written on bad input


def test_malformed_parameter(sweep_main, tmp_path):
    space = tiny(params={"lr": {"type": "float", "low": 1e-3, "high": 1e-4}})
    p = write(tmp_path, "s.json", space)
    assert_error(sweep_main("create", "--study", "s", "--storage", tmp_path / "db", "--space", p),
                 "params.lr", "must be below high")
    space = tiny(params={"lr": {"type": "uniform", "low": 0, "high": 1}})
    p = write(tmp_path, "s.json", space)
    assert_error(sweep_main("create", "--study", "s", "--storage", tmp_path / "db", "--space", p),
                 "params.lr.type", '"uniform"')


def test_unknown_config_key(sweep_main, tmp_path):
    space = tiny(params={"lrr": {"type": "float", "low": 1e-4, "high": 1e-3}})
    p = write(tmp_path, "s.json", space)
    assert_error(sweep_main("create", "--study", "s", "--storage", tmp_path / "db", "--space", p),
                 p, "params.lrr", "'lrr': unknown key")
    space = tiny(overrides={"total_stepz": 10})
    p = write(tmp_path, "s2.json", space)
    assert_error(sweep_main("create", "--study", "s", "--storage", tmp_path / "db", "--space", p),
                 "base_config + overrides", "'total_stepz': unknown key")
    space = tiny(params={"reward.deltaa": {"type": "float", "low": 1, "high": 2}})
    p = write(tmp_path, "s3.json", space)
    assert_error(sweep_main("create", "--study", "s", "--storage", tmp_path / "db", "--space", p),
                 "params.reward.deltaa", "unknown key")


def test_value_the_trainer_refuses(sweep_main, tmp_path):
    # batch_size above buffer_size (5000): a rule of the trainer's parser, not of the space file
    space = tiny(params={"batch_size": {"type": "int", "low": 32, "high": 8000}})
    p = write(tmp_path, "s.json", space)
    assert_error(sweep_main("create", "--study", "s", "--storage", tmp_path / "db", "--space", p),
                 "'params.batch_size' = 8000", "must not exceed buffer_size")


def test_evaluation_seeds_refused(sweep_main, tmp_path):
    space = tiny(validation={"seed_base": 1000000000})
    p = write(tmp_path, "s.json", space)
    assert_error(sweep_main("create", "--study", "s", "--storage", tmp_path / "db", "--space", p),
                 "validation.seed_base", "held-out")


def test_unreachable_storage(sweep_main, tmp_path):
    url = f"postgresql://sweep:secret@127.0.0.1:{free_port()}/none"
    assert_error(sweep_main("create", "--study", "s", "--storage", url, "--space", TINY),
                 "postgresql://sweep:***@127.0.0.1", "cannot connect")
    r = sweep_main("report", "--study", "s", "--storage", url)
    assert_error(r, "cannot connect")
    assert "secret" not in r.stderr
    assert_error(sweep_main("create", "--study", "s", "--storage", "mysql://x/y", "--space", TINY),
                 "unsupported scheme")
    assert_error(sweep_main("create", "--study", "s", "--storage", tmp_path / "no" / "db",
                       "--space", TINY), "does not exist")


def test_missing_storage_file_and_study(sweep_main, tmp_path):
    db = tmp_path / "db"
    assert_error(sweep_main("worker", "--study", "s", "--storage", db), str(db), "no such SQLite file")
    assert not db.exists()
    r = sweep_main("create", "--study", "first", "--storage", db, "--space", TINY)
    assert r.returncode == 0, r.stderr
    assert_error(sweep_main("worker", "--study", "nope", "--storage", db),
                 "study 'nope' not found", "studies there: first")
    assert_error(sweep_main("report", "--study", "nope", "--storage", db), "study 'nope' not found")
    # a study made by plain Optuna, not by create, has no space
    import optuna

    optuna.create_study(study_name="foreign", storage=f"sqlite:///{db}")
    assert_error(sweep_main("worker", "--study", "foreign", "--storage", db), "no space")


def test_different_space_refused(sweep_main, tmp_path):
    db = tmp_path / "db"
    r = sweep_main("create", "--study", "s", "--storage", db, "--space", TINY)
    assert r.returncode == 0, r.stderr
    r = sweep_main("create", "--study", "s", "--storage", db, "--space", TINY)
    assert r.returncode == 0 and "exists with this space" in r.stdout, r.stdout + r.stderr
    other = write(tmp_path, "other.json", tiny(trials=6))
    assert_error(sweep_main("create", "--study", "s", "--storage", db, "--space", other),
                 "study 's' already exists", "with another space")
    assert_error(sweep_main("worker", "--study", "s", "--storage", db, "--space", other),
                 "refusing to run trials of a different space")
    assert_error(sweep_main("worker", "--study", "s", "--storage", db, "--space-hash", "0" * 64),
                 "refusing")
    # nothing ran: no trial in the study
    import optuna

    assert optuna.load_study(study_name="s", storage=f"sqlite:///{db}").trials == []


def test_slurm_script(sweep_main, tmp_path):
    db = tmp_path / "db"
    assert sweep_main("create", "--study", "s", "--storage", db, "--space", TINY,
                 "--runs-dir", tmp_path / "runs").returncode == 0
    r = sweep_main("slurm", "--study", "s", "--storage", db, "--array", 3, "--time", "00:10:00")
    assert r.returncode == 0, r.stderr
    s = r.stdout
    assert s.startswith("#!/bin/bash\n")
    for line in ("#SBATCH --array=0-2", "#SBATCH --time=00:10:00", "#SBATCH --cpus-per-task=2",
                 "-m evade.sweep worker --study s", f"--storage sqlite:///{db}",
                 '--worker-index "$SLURM_ARRAY_TASK_ID"', "--space-hash "):
        assert line in s, (line, s)
    assert_error(sweep_main("slurm", "--study", "s", "--storage", db, "--array", 3, "--time", "soon"),
                 "--time 'soon'")


def test_foreign_run_directory_is_not_touched(sweep, sweep_main, tmp_path):
    # a run directory that another study (or anything else) left under the same --runs-dir
    runs = tmp_path / "runs"
    foreign = runs / "trial_00000"
    foreign.mkdir(parents=True)
    (foreign / "checkpoint.bin").write_text("someone else's")
    db = tmp_path / "db"
    assert sweep_main("create", "--study", "s", "--storage", db, "--space", TINY, "--runs-dir",
                      runs).returncode == 0
    r = sweep("worker", "--study", "s", "--storage", db, "--trials", 1, "--threads", 1)
    assert r.returncode == 0, r.stderr
    assert "is not this trial's" in r.stderr
    assert (foreign / "checkpoint.bin").read_text() == "someone else's"
    import optuna

    (t, _) = optuna.load_study(study_name="s", storage=f"sqlite:///{db}").trials  # + queued seed
    assert t.state.name == "FAIL" and "is not this trial's" in t.user_attrs["error"]
