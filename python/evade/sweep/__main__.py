"""`python3 -m evade.sweep`: the command line (create, worker, report, heldout, slurm).

Bad input exits 2 with `evade.sweep: error: ...` naming the file, field, URL or study.
"""

import argparse
import os
import sys
import warnings

from .errors import SweepError

PROG = "evade.sweep"


def _common(p):
    p.add_argument("--study", required=True, help="study name")
    p.add_argument("--storage", default="sweeps.db",
                   help="a SQLite file path (default sweeps.db), sqlite:///FILE or "
                        "postgresql://USER@HOST:PORT/DB")


def parse_args(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)

    c = sub.add_parser("create", help="create a study with its search space")
    _common(c)
    c.add_argument("--space", required=True, help="search-space file (JSON, docs/sweeps.md)")
    c.add_argument("--runs-dir", default=None,
                   help="where trials write their run directories (default runs/sweeps/STUDY)")
    c.add_argument("--workdir", default=".",
                   help="directory trainings run in; config paths are relative to it (default .)")
    c.add_argument("--heartbeat-interval", type=int, default=60,
                   help="seconds between a running trial's heartbeats (default 60)")
    c.add_argument("--grace-period", type=int, default=180,
                   help="seconds without a heartbeat after which a trial is failed and retried "
                        "(default 180)")
    c.add_argument("--max-retry", type=int, default=3,
                   help="retries of one trial whose worker died (default 3)")
    c.add_argument("--evade", default=None, help="the evade binary (default: $EVADE_BIN, build tree)")

    w = sub.add_parser("worker", help="run trials of a study")
    _common(w)
    w.add_argument("--trials", type=int, default=None,
                   help="at most this many trials in this worker (default: until the budget)")
    w.add_argument("--threads", type=int, default=2,
                   help="the trainer's and evaluator's threads (default 2)")
    w.add_argument("--space", default=None, help="refuse unless the study has this space")
    w.add_argument("--space-hash", default=None, help="refuse unless the study has this space hash")
    w.add_argument("--worker-index", type=int, default=None,
                   help="distinct per worker: sampler seed offset (default $SLURM_ARRAY_TASK_ID, "
                        "else the process id)")
    w.add_argument("--runs-dir", default=None, help="override the study's run directory root")
    w.add_argument("--workdir", default=None, help="override the study's working directory")
    w.add_argument("--poll", type=float, default=1.0, help="seconds between snapshot checks")
    w.add_argument("--evade", default=None, help="the evade binary (default: $EVADE_BIN, build tree)")

    r = sub.add_parser("report", help="table of trials, best configuration, seed statistics")
    _common(r)
    r.add_argument("--plot", default=None, help="write the plots to this PNG file")
    r.add_argument("--json", default=None, help="write the report as JSON to this file")

    h = sub.add_parser("heldout", help="each complete trial's best snapshot on the held-out "
                                       "evaluation protocol, and the mean +- std over trials")
    _common(h)
    h.add_argument("--json", default=None, help="write the figures as JSON to this file")
    h.add_argument("--datasets", default="1d,2d,3d,combined",
                   help="comma-separated datasets (default 1d,2d,3d,combined)")
    h.add_argument("--seeds", type=int, default=10, help="evaluation seeds (default 10)")
    h.add_argument("--episodes", type=int, default=100, help="episodes per seed (default 100)")
    h.add_argument("--threads", type=int, default=2, help="evade eval threads (default 2)")
    h.add_argument("--workdir", default=None, help="override the study's working directory")
    h.add_argument("--evade", default=None, help="the evade binary (default: $EVADE_BIN, build tree)")

    s = sub.add_parser("slurm", help="print an sbatch array script whose tasks are workers")
    _common(s)
    s.add_argument("--array", type=int, required=True, help="number of array tasks (workers)")
    s.add_argument("--time", default="02:00:00", help="time limit per task (default 02:00:00)")
    s.add_argument("--cpus", type=int, default=2, help="CPUs per task = worker --threads (default 2)")
    s.add_argument("--trials", type=int, default=None, help="at most this many trials per task")
    s.add_argument("--partition", default=None)
    s.add_argument("--log-dir", default=None, help="Slurm output files (default RUNS_DIR/slurm)")
    s.add_argument("--python", default=sys.executable, help="interpreter of the tasks")
    s.add_argument("--evade", default=None, help="the evade binary (default: $EVADE_BIN, build tree)")
    return ap.parse_args(argv)


def cmd_create(a):
    from .evade_cli import find_evade
    from .space import check_against_trainer, load_space, space_hash
    from .study import create

    if a.heartbeat_interval < 1 or a.grace_period < 1 or a.max_retry < 0:
        raise SweepError("--heartbeat-interval and --grace-period must be >= 1 s, --max-retry >= 0")
    space = load_space(a.space)
    evade = find_evade(a.evade)
    if not os.path.isdir(a.workdir):
        raise SweepError(f"--workdir '{a.workdir}': no such directory")
    check_against_trainer(space, a.space, evade, cwd=a.workdir)
    runs_dir = a.runs_dir or os.path.join("runs", "sweeps", a.study)
    study, created = create(a.study, a.storage, space, runs_dir, a.workdir, a.heartbeat_interval,
                            a.grace_period, a.max_retry)
    h = space_hash(space)
    print(f"{PROG}: study {a.study} {'created' if created else 'exists with this space'} "
          f"(space {h[:12]}, {len(space['params'])} parameters, budget {space['trials']} trials, "
          f"runs in {study.user_attrs['runs_dir']})")
    return 0


def cmd_worker(a):
    from .evade_cli import find_evade
    from .space import load_space, make_pruner, make_sampler, space_hash
    from .study import open_study
    from .worker import Worker

    if a.threads < 1 or (a.trials is not None and a.trials < 1) or a.poll <= 0:
        raise SweepError("--threads and --trials must be >= 1, --poll > 0")
    expect = a.space_hash
    if a.space:
        h = space_hash(load_space(a.space))
        if expect and expect != h:
            raise SweepError(f"--space '{a.space}' has hash {h[:12]}, --space-hash says "
                             f"{expect[:12]}")
        expect = h
    study = open_study(a.study, a.storage, expect_hash=expect, heartbeat=True)
    evade = find_evade(a.evade)
    attrs = study.user_attrs
    runs_dir = os.path.abspath(a.runs_dir or attrs["runs_dir"])
    workdir = os.path.abspath(a.workdir or attrs["workdir"])
    if not os.path.isdir(workdir):
        raise SweepError(f"working directory '{workdir}' (the study's, or --workdir) does not "
                         "exist on this machine: give --workdir")
    os.makedirs(runs_dir, exist_ok=True)
    index = a.worker_index
    if index is None:
        index = int(os.environ.get("SLURM_ARRAY_TASK_ID", os.getpid()))
    study.sampler = make_sampler(attrs["space"], index)
    study.pruner = make_pruner(attrs["space"])
    ran = Worker(study, evade, runs_dir, workdir, a.threads, a.poll).run(a.trials)
    print(f"{PROG}: worker {index}: {ran} trials run; study {a.study}: "
          f"{len(study.get_trials(deepcopy=False))} trials in storage")
    return 0


def cmd_report(a):
    from .report import collect, format_table, plot, write_json
    from .study import open_study

    study = open_study(a.study, a.storage)
    rep = collect(study)
    print(format_table(rep))
    if a.json:
        write_json(rep, a.json)
    if a.plot:
        plot(rep, study.user_attrs["space"], a.plot)
    return 0


def cmd_heldout(a):
    from .evade_cli import find_evade
    from .heldout import evaluate_study, format_table, parse_datasets, write_json
    from .study import open_study

    datasets = parse_datasets(a.datasets)
    study = open_study(a.study, a.storage)
    workdir = os.path.abspath(a.workdir or study.user_attrs["workdir"])
    rep = evaluate_study(study, find_evade(a.evade), datasets, a.seeds, a.episodes, a.threads,
                         workdir, progress=lambda m: print(f"{PROG}: {m}", file=sys.stderr))
    print(format_table(rep))
    if a.json:
        write_json(rep, a.json)
    return 0


def cmd_slurm(a):
    from .evade_cli import find_evade
    from .slurm import generate
    from .storage import normalise_url
    from .study import open_study

    study = open_study(a.study, a.storage)
    attrs = study.user_attrs
    if a.cpus < 1 or (a.trials is not None and a.trials < 1):
        raise SweepError("--cpus and --trials must be >= 1")
    package_parent = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    log_dir = os.path.abspath(a.log_dir or os.path.join(attrs["runs_dir"], "slurm"))
    os.makedirs(log_dir, exist_ok=True)  # Slurm does not create the --output directory
    sys.stdout.write(generate(a.study, normalise_url(a.storage), attrs["space_hash"], a.array,
                              a.time, a.cpus, a.trials, find_evade(a.evade), attrs["runs_dir"],
                              attrs["workdir"], a.python, package_parent, a.partition, log_dir))
    return 0


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    warnings.filterwarnings("ignore", message=".*experimental.*")  # Optuna's heartbeat, TPE flags
    # Optuna 3.1 deprecates trial.system_attrs, where its RetryFailedTrialCallback keeps the
    # retried trial's number: read there all the same.
    warnings.filterwarnings("ignore", message="system_attrs has been deprecated")
    try:
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
    except ImportError:
        pass  # reported by the command that needs it
    try:
        return {"create": cmd_create, "worker": cmd_worker, "report": cmd_report,
                "heldout": cmd_heldout, "slurm": cmd_slurm}[a.command](a)
    except SweepError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except ImportError as e:
        print(f"{PROG}: error: {e} (needs Debian's python3-optuna; run it with /usr/bin/python3)",
              file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
