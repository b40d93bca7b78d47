#!/usr/bin/python3
"""The safety filter's planning mode: tune its parameters with Optuna's TPE sampler.

Every trial runs `evade eval --controller policy+filter:MODEL,TRIAL.json` on validation seeds
(--seed-base, default 2,000,000: never the evaluation seeds 1,000,000,000+) and minimises the
collision rate plus a penalty of 10 per point of success below the raw policy's on the same seeds
(measured first), so a filter that only stops the arm cannot win. Trial 0 is the starting file's
parameters. Searched: plan_horizon, plan_margin, plan_margin_growth, forecast_window,
forecast_rate_step, forecast_refine (the rest as in --start).

    /usr/bin/python3 scripts/tune_safety_filter_optuna.py --out runs/planning_tpe.json --budget 30

Writes the best parameter file (the safety filter's format, docs/safety_filter.md) with every
trial in its "tuning" block. Needs Debian's python3-optuna (scripts/setup.sh).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

try:
    import optuna
except ImportError:  # pragma: no cover - message for a missing package
    sys.exit("tune_safety_filter_optuna.py: needs python3-optuna (apt-get install python3-optuna)")

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", required=True, help="parameter file to write")
    p.add_argument("--start", default=os.path.join(ROOT, "models", "safety_filter_planning.json"),
                   help="starting parameter file (trial 0; the keys not searched)")
    p.add_argument("--model", default=os.path.join(ROOT, "models", "policy.safetensors"))
    p.add_argument("--dataset", default="combined", choices=["1d", "2d", "3d", "combined"])
    p.add_argument("--budget", type=int, default=30, help="trials (default 30)")
    p.add_argument("--evade", default=os.path.join(ROOT, "build", "bin", "evade"), help="the evade binary")
    p.add_argument("--seed-base", type=int, default=2_000_000, help="first validation seed")
    p.add_argument("--seeds", type=int, default=30, help="validation seeds per trial (default 30)")
    p.add_argument("--episodes", type=int, default=100, help="episodes per seed (default 100)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seed", type=int, default=1, help="TPE sampler seed (default 1)")
    a = p.parse_args()
    if a.budget < 1 or a.seeds < 1 or a.episodes < 1 or a.threads < 1:
        p.error("--budget, --seeds, --episodes and --threads must be >= 1")
    if a.seed_base >= 1_000_000_000:
        p.error("--seed-base %d: the evaluation seeds start at 1,000,000,000; tune on validation "
                "seeds only" % a.seed_base)
    return a


def evaluate(a, controller):
    """Success and collision rate (%) of one `evade eval` run."""
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        cmd = [a.evade, "eval", "--controller", controller, "--dataset", a.dataset,
               "--seed-base", str(a.seed_base), "--seeds", str(a.seeds), "--episodes",
               str(a.episodes), "--threads", str(a.threads), "--json", out.name]
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            sys.exit("tune_safety_filter_optuna.py: %s failed (%d):\n%s"
                     % (" ".join(cmd), r.returncode, r.stderr))
        s = json.load(open(out.name))["summary"]
        return s["success"]["mean"], s["collision"]["mean"]


def main():
    a = parse_args()
    try:
        start = json.load(open(a.start))
    except (OSError, ValueError) as e:
        sys.exit("tune_safety_filter_optuna.py: --start '%s': %s" % (a.start, e))
    params = dict(start["params"])
    params["planner"] = 1
    t0 = time.time()
    raw_success, raw_collision = evaluate(a, "policy:" + a.model)
    print("raw policy: success %.2f %%, collision %.2f %%" % (raw_success, raw_collision), flush=True)
    trials = []

    def objective(trial):
        p = dict(params)
        p["plan_horizon"] = trial.suggest_int("plan_horizon", 6, 25)
        p["plan_margin"] = trial.suggest_float("plan_margin", 0.01, 0.07)
        p["plan_margin_growth"] = trial.suggest_float("plan_margin_growth", 0.0, 0.3)
        p["forecast_window"] = trial.suggest_int("forecast_window", 20, 40)
        p["forecast_rate_step"] = trial.suggest_categorical("forecast_rate_step", [0.5, 1.0, 2.0])
        p["forecast_refine"] = trial.suggest_int("forecast_refine", 2, 16)
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump({"format": "evade-safety-filter-params", "version": 1, "params": p}, f)
            path = f.name
        try:
            success, collision = evaluate(a, "policy+filter:%s,%s" % (a.model, path))
        finally:
            os.unlink(path)
        value = collision + 10.0 * max(0.0, raw_success - success)
        trials.append({"number": trial.number, "params": {k: p[k] for k in trial.params},
                       "success": success, "collision": collision, "objective": value})
        print("trial %d: success %.2f collision %.2f objective %.3f %s"
              % (trial.number, success, collision, value, trial.params), flush=True)
        return value

    study = optuna.create_study(direction="minimize",
                                sampler=optuna.samplers.TPESampler(seed=a.seed, n_startup_trials=8))
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study.enqueue_trial({k: params[k] for k in ["plan_horizon", "plan_margin", "plan_margin_growth",
                                                 "forecast_window", "forecast_rate_step",
                                                 "forecast_refine"]})
    study.optimize(objective, n_trials=a.budget)
    best = dict(params)
    best.update(study.best_trial.params)
    doc = {"format": "evade-safety-filter-params", "version": 1, "params": best,
           "tuning": {"method": "Optuna TPE (scripts/tune_safety_filter_optuna.py), objective "
                                "collision %% + 10 x success points below the raw policy's",
                      "dataset": a.dataset, "seed_base": a.seed_base, "seeds": a.seeds,
                      "episodes_per_seed": a.episodes, "raw_policy": {"success": raw_success,
                                                                      "collision": raw_collision},
                      "best_trial": study.best_trial.number, "wall_time_s": time.time() - t0,
                      "trials": trials}}
    tmp = a.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, a.out)  # no half-written file
    print("best trial %d: %s -> %s" % (study.best_trial.number, study.best_trial.params, a.out))


if __name__ == "__main__":
    main()
