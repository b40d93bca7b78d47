"""Held-out figures of a study: each complete trial's best snapshot (chosen on validation seeds)
evaluated by `evade eval` on the evaluation protocol (seeds from 1,000,000,000, benchmark.md),
per dataset, and the mean +- sample std over the trials. For reporting only: no trial is chosen
or pruned on these seeds.
"""

import json
import math
import os

from .errors import SweepError
from .evade_cli import EVAL_SEED_BASE, eval_summary
from .report import mean_std

DATASETS = ("1d", "2d", "3d", "combined")


def _mean_std(xs):
    m, s = mean_std(xs)
    return m, None if math.isnan(s) else s  # one trial: no std (JSON has no NaN)


def parse_datasets(text):
    names = [d.strip() for d in text.split(",") if d.strip()]
    bad = [d for d in names if d not in DATASETS]
    if not names or bad:
        raise SweepError(f"--datasets '{text}': expected a comma-separated list of "
                         f"{', '.join(DATASETS)}")
    return names


def evaluate_study(study, evade, datasets, seeds, episodes, threads, workdir, progress=print):
    """The held-out report as a dict (what --json writes). SweepError if a complete trial's best
    snapshot is missing (its run directory stays on the machine that trained it)."""
    from optuna.trial import TrialState

    if seeds < 1 or episodes < 1 or threads < 1:
        raise SweepError("--seeds, --episodes and --threads must be >= 1")
    trials = []
    for t in study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        ua = t.user_attrs
        snap = ua.get("best_snapshot")
        if not snap:
            raise SweepError(f"trial {t.number}: no best_snapshot attribute")
        if not os.path.isfile(snap):
            raise SweepError(f"trial {t.number}: best snapshot '{snap}' not found (run "
                             "directories stay where the trial ran)")
        row = {"trial": t.number, "seed": ua.get("seed"),
               "params": {k: v for k, v in t.params.items() if k != "seed"},
               "best_snapshot": snap, "best_snapshot_step": ua.get("best_step"),
               "validation_success": (ua.get("best") or {}).get("success"),
               "validation_collision": (ua.get("best") or {}).get("collision"), "heldout": {}}
        for d in datasets:
            s, version = eval_summary(evade, snap, d, seeds, episodes, EVAL_SEED_BASE, threads,
                                      cwd=workdir)
            row["heldout"][d] = {
                "success": s["success"]["mean"], "success_std": s["success"]["std"],
                "collision": s["collision"]["mean"], "collision_std": s["collision"]["std"],
                "collision_moving": s.get("collision_moving", {}).get("mean"),
                "benchmark_version": version}
            progress(f"trial {t.number} (seed {row['seed']}) {d}: success {s['success']['mean']:.1f} "
                     f"collision {s['collision']['mean']:.1f} %")
        trials.append(row)
    summary = {}
    for d in datasets:
        if not trials:
            break
        sm, ss = _mean_std([r["heldout"][d]["success"] for r in trials])
        cm, cs = _mean_std([r["heldout"][d]["collision"] for r in trials])
        summary[d] = {"n": len(trials), "success_mean": sm, "success_std": ss,
                      "collision_mean": cm, "collision_std": cs}
    return {
        "comment": f"Held-out evaluation (evade eval, {seeds} seeds x {episodes} episodes from "
                   f"{EVAL_SEED_BASE:,}, policy:) of each complete trial's best snapshot of study "
                   f"{study.study_name}; per dataset the success / collision % mean and std over "
                   "the seeds, and in summary over the trials (sample std). python3 -m "
                   "evade.sweep heldout, docs/sweeps.md.",
        "study": study.study_name,
        "protocol": {"seeds": seeds, "episodes": episodes, "seed_base": EVAL_SEED_BASE},
        "trials": trials, "summary": summary}


def format_table(rep):
    lines = []
    datasets = list(rep["summary"]) or list(DATASETS)
    lines.append(f"{'#':>4} {'seed':>5} {'step':>8}  " +
                 "  ".join(f"{d + ' succ/coll %':>18}" for d in datasets))
    for r in rep["trials"]:
        cells = [f"{r['heldout'][d]['success']:8.1f} / {r['heldout'][d]['collision']:5.1f}"
                 for d in datasets]
        lines.append(f"{r['trial']:>4} {str(r['seed']):>5} {str(r['best_snapshot_step']):>8}  " +
                     "  ".join(f"{c:>18}" for c in cells))
    for d, s in rep["summary"].items():
        sd = lambda x: "nan" if x is None else f"{x:.2f}"
        lines.append(f"{d}: n={s['n']} success {s['success_mean']:.2f} +- {sd(s['success_std'])}, "
                     f"collision {s['collision_mean']:.2f} +- {sd(s['collision_std'])}")
    return "\n".join(lines)


def write_json(rep, path):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(rep, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)  # no half-written file
