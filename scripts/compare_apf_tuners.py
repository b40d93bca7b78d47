#!/usr/bin/python3
"""Hand-picked APF vs Optuna TPE vs the Ceres fit, on the benchmark's evaluation protocol.

Per dataset: (with --tune) runs `evade fit-apf` and scripts/tune_apf_optuna.py with the same
budget (Ceres: starts = MuJoCo validations; TPE: trials = `evade eval` calls on the training
seeds), writing models/apf_DATASET.json and models/apf_DATASET_tpe.json; then evaluates the
hand-picked parameters (`apf`), the TPE file and the Ceres file with `evade eval` on the held-out
protocol (10 seeds x 100 episodes from seed 1000000000) and prints the table of docs/apf.md:
success / collision / failure (mean +- std over seeds) and each tuner's wall and CPU time.

    /usr/bin/python3 scripts/compare_apf_tuners.py --tune --datasets 2d
    /usr/bin/python3 scripts/compare_apf_tuners.py --datasets 1d,2d,3d,combined   # existing files
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--datasets", default="1d,2d,3d,combined")
    p.add_argument("--tune", action="store_true", help="run both tuners first (else use the existing files)")
    p.add_argument("--budget", type=int, default=16, help="evaluations per tuner (default 16)")
    p.add_argument("--tpe-extra-budget", type=int, default=0,
                   help="also run TPE with this many trials (models/apf_DATASET_tpeN.json) and evaluate it")
    p.add_argument("--evade", default=os.path.join(ROOT, "build", "bin", "evade"))
    p.add_argument("--models", default=os.path.join(ROOT, "models"))
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seeds", type=int, default=10, help="evaluation seeds (default 10)")
    p.add_argument("--episodes", type=int, default=100, help="evaluation episodes per seed (default 100)")
    p.add_argument("--json", help="write all rows as JSON")
    return p.parse_args()


def run(cmd):
    t0 = time.monotonic()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        sys.exit("compare_apf_tuners.py: %s failed (%d):\n%s" % (" ".join(cmd), r.returncode, r.stderr))
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return r.stdout, time.monotonic() - t0, cpu


def evaluate(a, controller, dataset, tag):
    out = os.path.join(a.models, ".eval_%s_%s.json" % (dataset, tag))
    run([a.evade, "eval", "--controller", controller, "--dataset", dataset, "--seeds", str(a.seeds),
         "--episodes", str(a.episodes), "--threads", str(a.threads), "--json", out])
    with open(out) as f:
        s = json.load(f)["summary"]
    os.remove(out)
    return s


def main():
    a = parse_args()
    rows = []
    for d in a.datasets.split(","):
        ceres = os.path.join(a.models, "apf_%s.json" % d)
        tpe = os.path.join(a.models, "apf_%s_tpe.json" % d)
        extra = os.path.join(a.models, "apf_%s_tpe%d.json" % (d, a.tpe_extra_budget))
        tuned = [("hand-picked", "apf", None), ("optuna-tpe", "apf:" + tpe, tpe), ("ceres", "apf:" + ceres, ceres)]
        if a.tpe_extra_budget:
            tuned.insert(2, ("optuna-tpe x%d" % a.tpe_extra_budget, "apf:" + extra, extra))
        if a.tune:
            print("== %s: fit-apf (budget %d)" % (d, a.budget), file=sys.stderr)
            run([a.evade, "fit-apf", "--dataset", d, "--out", ceres, "--budget", str(a.budget), "--threads",
                 str(a.threads), "--quiet"])
            print("== %s: tune_apf_optuna (budget %d)" % (d, a.budget), file=sys.stderr)
            run([sys.executable, os.path.join(ROOT, "scripts", "tune_apf_optuna.py"), "--dataset", d, "--out", tpe,
                 "--budget", str(a.budget), "--evade", a.evade, "--threads", str(a.threads), "--quiet"])
            if a.tpe_extra_budget:
                print("== %s: tune_apf_optuna (budget %d)" % (d, a.tpe_extra_budget), file=sys.stderr)
                run([sys.executable, os.path.join(ROOT, "scripts", "tune_apf_optuna.py"), "--dataset", d, "--out",
                     extra, "--budget", str(a.tpe_extra_budget), "--evade", a.evade, "--threads", str(a.threads),
                     "--quiet"])
        for name, controller, path in tuned:
            info = {}
            if path:
                with open(path) as f:
                    info = json.load(f)
            print("== %s: evaluating %s" % (d, name), file=sys.stderr)
            s = evaluate(a, controller, d, name.replace(" ", "_"))
            rows.append({"dataset": d, "tuner": name, "summary": s, "budget": info.get("budget"),
                         "wall_time_s": info.get("wall_time_s"), "cpu_time_s": info.get("cpu_time_s"),
                         "params": info.get("params")})

    def ms(s, k):
        return "%.1f ± %.1f" % (s[k]["mean"], s[k]["std"])

    def t(x):
        return "—" if x is None else "%.0f" % x

    print("| dataset | APF parameters | success % | collision % | failure % | episode length | budget | "
          "tuner wall s | tuner CPU s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        s = r["summary"]
        print("| %s | %s | %s | %s | %s | %.0f | %s | %s | %s |" %
              (r["dataset"], r["tuner"], ms(s, "success"), ms(s, "collision"), ms(s, "failure"),
               s["episode_length"]["mean"], r["budget"] if r["budget"] else "—", t(r["wall_time_s"]),
               t(r["cpu_time_s"])))
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"seeds": a.seeds, "episodes": a.episodes, "rows": rows}, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
