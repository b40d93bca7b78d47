"""A sweep worker: takes trials from the study and runs each as an `evade train` subprocess.

One trial = one training run in RUNS_DIR/trial_NNNNN (NNNNN = the trial's number, or for a retry
the number of the trial it retries, so the retry resumes that run from its last checkpoint).
While the trainer runs, every new snapshot (snapshots/policy_STEPS.safetensors, one per
checkpoint) is evaluated on the study's validation seeds by `evade eval`, reported to Optuna as
the intermediate value at STEPS (single objective: the pruner may then stop the trial), and kept
in RUN/sweep_validation.json so that a resumed trial does not evaluate it again. The trial's
value is the best (or last) snapshot's validation success, and collision rate when that is an
objective; the run directory, snapshots, best snapshot, the trainer's last metrics row and the
wall time to the first snapshot at or above the threshold are recorded as user attributes.

Heartbeats: the storage records one every heartbeat_interval seconds while a trial runs. A worker
that dies (kill -9, node loss, Slurm's time limit) stops beating; the next worker that looks
finds the trial older than grace_period, marks it FAIL, and RetryFailedTrialCallback queues a
copy (same parameters, user attributes, system attribute failed_trial), which some worker then
runs. A finished trial can no longer change state (Optuna refuses), so none is counted twice.
Budget: a worker starts a new configuration only while finished + running + queued trials leave
room in the space's "trials"; when none is left but some run elsewhere it waits (so that it can
retry them if their worker dies) and stops once the budget is finished.
"""

import json
import os
import re
import shutil
import signal
import socket
import sys
import time

from .errors import SweepError
from .evade_cli import evaluate, popen
from .space import suggest, trial_config

_SNAPSHOT = re.compile(r"policy_(\d+)\.safetensors$")


class TrialFailed(Exception):
    """The trainer or an evaluation failed: the trial is marked FAIL with the message."""


class _Stop:
    """SIGTERM/SIGINT: stop the trainer (it checkpoints) and leave the trial to the heartbeat."""

    requested = False
    child = None

    @classmethod
    def handler(cls, signum, frame):
        cls.requested = True
        if cls.child is not None and cls.child.poll() is None:
            cls.child.send_signal(signal.SIGTERM)


def _log(msg):
    print(f"evade.sweep worker[{os.getpid()}]: {msg}", file=sys.stderr, flush=True)


def _write_json_atomic(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _metrics_rows(run_dir):
    path = os.path.join(run_dir, "metrics.csv")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        lines = f.read().strip().splitlines()
    if len(lines) < 2:
        return []
    header = lines[0].split(",")
    rows = []
    for line in lines[1:]:
        cols = line.split(",")
        if len(cols) == len(header):
            rows.append({h: float(c) for h, c in zip(header, cols)})
    return rows


def _wall_at(rows, step):
    """The trainer's wall time at the last metrics row at or before step (None before the first)."""
    best = None
    for r in rows:
        if r["steps"] <= step:
            best = r["wall_time_s"]
    return best


def rank_key(s):
    """Snapshot ranking of scripts/validate_snapshots.py: success, then fewer collisions, then
    the later step."""
    return (-s["success"], s["collision"], -s["step"])


class Worker:
    def __init__(self, study, evade, runs_dir, workdir, threads, poll_s=1.0):
        self.study = study
        self.space = study.user_attrs["space"]
        self.evade = evade
        self.runs_dir = runs_dir
        self.workdir = workdir
        self.threads = threads
        self.poll_s = poll_s
        self.repeats = self.space["seeds"]["values"] if self.space["seeds"]["mode"] == "repeat" \
            else None

    # --- the budget -------------------------------------------------------------------------
    def _counts(self):
        from optuna.trial import TrialState

        trials = self.study.get_trials(deepcopy=False)
        retried = {n for t in trials for n in t.system_attrs.get("retry_history", [])}
        done = sum(1 for t in trials if t.state in (TrialState.COMPLETE, TrialState.PRUNED) or
                   (t.state == TrialState.FAIL and t.number not in retried))
        running = sum(1 for t in trials if t.state == TrialState.RUNNING)
        waiting = sum(1 for t in trials if t.state == TrialState.WAITING)
        return done, running, waiting

    def _fail_stale(self):
        import optuna

        try:
            optuna.storages.fail_stale_trials(self.study)
        except RuntimeError as e:  # another worker failed the same trial first
            _log(f"stale check: {e}")

    def run(self, max_trials=None):
        """Runs trials until the budget is finished or max_trials ran here; returns how many."""
        for s in (signal.SIGTERM, signal.SIGINT):
            signal.signal(s, _Stop.handler)
        budget = self.space["trials"]
        per_config = len(self.repeats) if self.repeats else 1
        ran = 0
        while max_trials is None or ran < max_trials:
            if _Stop.requested:
                break
            self._fail_stale()
            done, running, waiting = self._counts()
            if done >= budget:
                break
            if waiting == 0 and done + running + per_config > budget:
                time.sleep(self.poll_s)  # the rest runs elsewhere; retry it if its worker dies
                continue
            try:
                self.study.optimize(self._objective, n_trials=1, catch=(TrialFailed,),
                                    gc_after_trial=False, show_progress_bar=False)
            except RuntimeError as e:
                if "already finished" not in str(e):
                    raise
                _log(f"race with another worker, going on: {e}")  # its stale check came first
                continue
            ran += 1
        return ran

    # --- one trial --------------------------------------------------------------------------
    def _objective(self, trial):
        import optuna

        space = self.space
        params = suggest(trial, space)
        mode = space["seeds"]["mode"]
        if mode == "repeat":
            if "seed_index" not in trial.user_attrs:  # a new configuration: queue its other seeds
                trial.set_user_attr("config_id", trial.number)
                trial.set_user_attr("seed_index", 0)
                for k in range(1, len(self.repeats)):
                    self.study.enqueue_trial(trial.params, user_attrs={
                        "config_id": trial.number, "seed_index": k})
            seed = self.repeats[trial.user_attrs["seed_index"]]
        elif mode == "choices":
            seed = params["seed"]
        else:
            seed = None
        root = trial.system_attrs.get("failed_trial", trial.number)
        run_dir = os.path.join(self.runs_dir, f"trial_{root:05d}")
        config = trial_config(space, params, seed, f"{self.study.study_name}_t{root}", self.threads)
        trial.set_user_attr("run_dir", run_dir)
        trial.set_user_attr("seed", config.get("seed"))
        trial.set_user_attr("worker", f"{socket.gethostname()}:{os.getpid()}")
        if "failed_trial" in trial.system_attrs:
            trial.set_user_attr("retry_of", root)
        _log(f"trial {trial.number} (run {os.path.basename(run_dir)}, seed {config.get('seed')}): "
             f"{json.dumps(params)}")
        # The run directory says whose it is, so that two studies given the same --runs-dir never
        # resume or delete each other's runs.
        owner = {"study": self.study.study_name, "space_hash": self.study.user_attrs["space_hash"],
                 "trial": root}
        marker = os.path.join(run_dir, "sweep_trial.json")
        if os.path.exists(run_dir):
            found = None
            if os.path.exists(marker):
                with open(marker) as f:
                    found = json.load(f)
            if found != owner:
                raise self._failed(trial, f"run directory '{run_dir}' exists and is not this "
                                   f"trial's (its sweep_trial.json: {json.dumps(found)}); give "
                                   "the study its own --runs-dir")
        resume = os.path.exists(os.path.join(run_dir, "checkpoint.bin"))
        if not resume and os.path.exists(run_dir):
            shutil.rmtree(run_dir)  # killed before its first checkpoint: start again
        os.makedirs(run_dir, exist_ok=True)
        _write_json_atomic(marker, owner)
        trial.set_user_attr("resumed", resume)
        if resume:
            cmd = [self.evade, "train", "--resume", run_dir]
        else:
            cfg_path = os.path.join(run_dir, "sweep_config.json")
            _write_json_atomic(cfg_path, config)
            cmd = [self.evade, "train", "--config", cfg_path, "--out", run_dir]
        t0 = time.monotonic()
        snaps = self._train_and_validate(trial, cmd, run_dir)
        rows = _metrics_rows(run_dir)
        trial.set_user_attr("wall_s", round(time.monotonic() - t0, 2))
        if rows:
            last = rows[-1]
            trial.set_user_attr("metrics", {k: last[k] for k in (
                "steps", "updates", "wall_time_s", "steps_per_s", "success_rate",
                "collision_rate")})
        trial.set_user_attr("snapshots", snaps)
        if not snaps:
            raise self._failed(trial, f"{run_dir}: no snapshot to validate")
        best = min(snaps, key=rank_key)
        last_snap = max(snaps, key=lambda s: s["step"])
        chosen = best if space["select"] == "best" else last_snap
        trial.set_user_attr("best_snapshot", best["path"])
        trial.set_user_attr("best_step", best["step"])
        trial.set_user_attr("best", {"success": best["success"], "collision": best["collision"]})
        trial.set_user_attr("last", {"success": last_snap["success"],
                                     "collision": last_snap["collision"],
                                     "step": last_snap["step"]})
        reached = [s for s in sorted(snaps, key=lambda s: s["step"])
                   if s["success"] >= space["threshold"]]
        trial.set_user_attr("time_to_threshold_s", reached[0]["wall_s"] if reached else None)
        trial.set_user_attr("steps_to_threshold", reached[0]["step"] if reached else None)
        if getattr(self, "_pruned", False):
            raise optuna.TrialPruned()
        t_reach = reached[0]["wall_s"] if reached else None
        if t_reach is None:  # never reached: twice the training time, worse than any that did
            t_reach = 2 * (rows[-1]["wall_time_s"] if rows else time.monotonic() - t0)
        values = [t_reach if o == "time_to_threshold" else chosen[o] for o in space["objectives"]]
        _log(f"trial {trial.number} done: " + ", ".join(
            f"{o} {v:.2f}" for o, v in zip(space["objectives"], values)) +
            f" (snapshot step {chosen['step']})")
        return values[0] if len(values) == 1 else values

    def _failed(self, trial, msg):
        trial.set_user_attr("error", msg)
        _log(f"trial {trial.number} failed: {msg}")
        return TrialFailed(msg)

    def _train_and_validate(self, trial, cmd, run_dir):
        """Runs the trainer, validating each new snapshot as it appears; returns the snapshots."""
        space = self.space
        val = space["validation"]
        tag = f"{val['dataset']} {val['seeds']}x{val['episodes']} {val['seed_base']}"
        cache_path = os.path.join(run_dir, "sweep_validation.json")
        cache = {}
        if os.path.exists(cache_path):
            with open(cache_path) as f:
                stored = json.load(f)
            if stored.get("validation") == tag:
                cache = stored["snapshots"]
        single = len(space["objectives"]) == 1
        self._pruned = False
        self._stopped_at_threshold = False
        log = open(os.path.join(run_dir, "train.log"), "a")
        child = popen(cmd, stdout=log, stderr=log, cwd=self.workdir)
        _Stop.child = child
        snaps = {}
        try:
            while True:
                finished = child.poll() is not None
                if _Stop.requested:
                    child.wait()
                    _log(f"stopped by a signal: trial {trial.number} left to the heartbeat "
                         "(its trainer wrote a checkpoint; the retry resumes from it)")
                    os._exit(143)  # no tell: the trial stays RUNNING until it goes stale
                snap_dir = os.path.join(run_dir, "snapshots")
                names = sorted(n for n in (os.listdir(snap_dir) if os.path.isdir(snap_dir) else [])
                               if _SNAPSHOT.match(n))
                rows = None
                for name in names:
                    if name in snaps:
                        continue
                    step = int(_SNAPSHOT.match(name).group(1))
                    path = os.path.join(snap_dir, name)
                    if name in cache:
                        success, collision = cache[name]
                    else:
                        try:
                            success, collision = evaluate(self.evade, path, val, self.threads,
                                                          cwd=self.workdir)
                        except SweepError as e:
                            child.terminate()
                            child.wait()
                            raise self._failed(trial, str(e))
                        cache[name] = [success, collision]
                        _write_json_atomic(cache_path, {"validation": tag, "snapshots": cache})
                    if rows is None:
                        rows = _metrics_rows(run_dir)
                    snaps[name] = {"step": step, "path": path, "success": success,
                                   "collision": collision, "wall_s": _wall_at(rows, step)}
                    _log(f"trial {trial.number}: step {step}: validation success {success:.1f} %, "
                         f"collision {collision:.1f} %")
                    if single:
                        trial.report(success, step)
                        if trial.should_prune() and child.poll() is None:
                            _log(f"trial {trial.number}: pruned at step {step}")
                            self._pruned = True
                            child.terminate()  # SIGTERM: the trainer checkpoints and stops
                    if (space.get("stop_at_threshold") and success >= space["threshold"]
                            and child.poll() is None):
                        _log(f"trial {trial.number}: {success:.1f} % >= {space['threshold']} % at "
                             f"step {step}: stopping the trainer (stop_at_threshold)")
                        self._stopped_at_threshold = True
                        child.terminate()
                if finished or self._pruned or getattr(self, "_stopped_at_threshold", False):
                    break
                time.sleep(self.poll_s)
            rc = child.wait()
        finally:
            _Stop.child = None
            log.close()
        if rc != 0 and not (self._pruned or self._stopped_at_threshold):
            with open(os.path.join(run_dir, "train.log")) as f:
                tail = " | ".join(f.read().strip().splitlines()[-3:])
            raise self._failed(trial, f"`{' '.join(cmd)}` exited {rc}: {tail}")
        return sorted(snaps.values(), key=lambda s: s["step"])
