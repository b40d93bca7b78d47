#!/usr/bin/python3
"""The paper's APF baseline: tune the APF parameters with Optuna's TPE sampler.

Every trial runs `evade eval --controller apf:TRIAL.json` on the training seeds (the seeds whose
episodes the Ceres fit rolls out, 100000000 + 0..seeds-1) and maximises the success rate. The
parameter space (names, admissible ranges, hand-picked values) is read from
`evade fit-apf --describe-params`, so both tuners search the same box, log-uniformly. Trial 0 is
the hand-picked parameters (the Ceres fit screens them too). The number of trials is the budget:
give it the Ceres fit's --budget for the comparison of docs/apf.md.

    /usr/bin/python3 scripts/tune_apf_optuna.py --dataset 2d --out models/apf_2d_tpe.json --budget 16

Writes the parameter file (train/apf_params_file.hpp format) with the trials and the wall time.
Needs Debian's python3-optuna (scripts/setup.sh).
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

try:
    import optuna
except ImportError:  # pragma: no cover - message for a missing package
    sys.exit("tune_apf_optuna.py: needs python3-optuna (apt-get install python3-optuna)")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dataset", required=True, choices=["1d", "2d", "3d", "combined"])
    p.add_argument("--out", required=True, help="parameter file to write (models/apf_DATASET_tpe.json)")
    p.add_argument("--budget", type=int, default=16, help="trials = evade eval calls (default 16)")
    p.add_argument("--evade", default=os.path.join(ROOT, "build", "bin", "evade"), help="the evade binary")
    p.add_argument("--seeds", type=int, default=2, help="training seeds per trial (default 2)")
    p.add_argument("--episodes", type=int, default=100, help="episodes per seed per trial (default 100)")
    p.add_argument("--threads", type=int, default=2, help="evade eval --threads (default 2)")
    p.add_argument("--seed", type=int, default=1, help="TPE sampler seed (default 1)")
    p.add_argument("--startup-trials", type=int, default=None,
                   help="random trials before TPE models the space (default min(10, max(1, budget // 4)))")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args()
    if a.budget < 1 or a.seeds < 1 or a.episodes < 1 or a.threads < 1:
        p.error("--budget, --seeds, --episodes and --threads must be >= 1")
    return a


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("tune_apf_optuna.py: %s failed (%d):\n%s" % (" ".join(cmd), r.returncode, r.stderr))
    return r.stdout


def main():
    a = parse_args()
    t_start = time.monotonic()
    space = json.loads(run([a.evade, "fit-apf", "--describe-params"]))
    train_base = space["train_seed_base"]
    names = [p["name"] for p in space["params"]]
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    startup = a.startup_trials if a.startup_trials is not None else min(10, max(1, a.budget // 4))
    sampler = optuna.samplers.TPESampler(seed=a.seed, n_startup_trials=startup)
    study = optuna.create_study(direction="maximize", sampler=sampler)
    study.enqueue_trial({p["name"]: p["hand_picked"] for p in space["params"]})
    tmp = tempfile.mkdtemp(prefix="apf_tpe_")
    trials = []

    def objective(trial):
        params = {p["name"]: trial.suggest_float(p["name"], p["lower"], p["upper"], log=True)
                  for p in space["params"]}
        pfile = os.path.join(tmp, "trial.json")
        rfile = os.path.join(tmp, "report.json")
        with open(pfile, "w") as f:
            json.dump({"params": params}, f)
        t0 = time.monotonic()
        run([a.evade, "eval", "--controller", "apf:" + pfile, "--dataset", a.dataset, "--seeds", str(a.seeds),
             "--episodes", str(a.episodes), "--seed-base", str(train_base), "--threads", str(a.threads),
             "--json", rfile])
        with open(rfile) as f:
            summary = json.load(f)["summary"]
        rec = {"number": trial.number, "params": params, "success": summary["success"]["mean"],
               "collision": summary["collision"]["mean"], "failure": summary["failure"]["mean"],
               "wall_time_s": time.monotonic() - t0}
        trials.append(rec)
        if not a.quiet:
            best = max(t["success"] for t in trials)
            print("tpe %s trial %d/%d: %.1f%% success %.1f%% collision (%.1f s), best %.1f%%" %
                  (a.dataset, trial.number + 1, a.budget, rec["success"], rec["collision"], rec["wall_time_s"], best),
                  file=sys.stderr)
        return rec["success"]

    study.optimize(objective, n_trials=a.budget)
    best = max(trials, key=lambda t: (t["success"], -t["collision"]))
    wall = time.monotonic() - t_start
    cpu = 0.0  # this process and every evade it ran, user + system
    for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN):
        ru = resource.getrusage(who)
        cpu += ru.ru_utime + ru.ru_stime
    out = {
        "format": "evade-apf-params",
        "version": 1,
        "tuner": "optuna-tpe",
        "optuna_version": optuna.__version__,
        "dataset": a.dataset,
        "params": {n: best["params"][n] for n in names},
        "seeds": [train_base + s for s in range(a.seeds)],
        "train_episodes_per_seed": a.episodes,
        "objective": {"success": best["success"], "collision": best["collision"], "failure": best["failure"],
                      "trial": best["number"]},
        "budget": a.budget,
        "sampler": {"name": "TPESampler", "seed": a.seed, "n_startup_trials": startup},
        "trials": trials,
        "wall_time_s": wall,
        "cpu_time_s": cpu,
    }
    tmp_out = a.out + ".tmp"
    with open(tmp_out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    os.replace(tmp_out, a.out)
    for name in ("trial.json", "report.json"):
        path = os.path.join(tmp, name)
        if os.path.exists(path):
            os.remove(path)
    os.rmdir(tmp)
    print("tpe %s: best trial %d, %.1f%% success on the training seeds, %.1f s wall, %.1f s cpu; wrote %s" %
          (a.dataset, best["number"], best["success"], wall, cpu, a.out))


if __name__ == "__main__":
    main()
