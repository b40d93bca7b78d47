"""The study's report: a table of trials, the best configuration, mean +- std over seeds of each
repeated configuration, optional plots (optimisation history, one slice per parameter, or the
Pareto front of a two-objective study) and a JSON file with all of it.

Only COMPLETE trials count; a FAIL trial that was retried shows as "retried" with the number of
its retry, so every training run appears once among the finished ones.
"""

import json
import math
import os




_AXIS = {"success": "validation success %", "collision": "validation collision %",
         "time_to_threshold": "wall time to the threshold, s"}


def mean_std(xs):
    m = sum(xs) / len(xs)
    s = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else float("nan")
    return m, s


def _decode_params(space, params):
    """Optuna's stored values back into config values (categoricals are stored as JSON text)."""
    out = {}
    for name, v in params.items():
        p = space["params"].get(name)
        out[name] = json.loads(v) if p is not None and p["type"] == "categorical" else v
    return out


def collect(study):
    """The report as a dict (what --json writes)."""
    from optuna.trial import TrialState

    space = study.user_attrs["space"]
    trials = study.get_trials(deepcopy=False)
    retry_of = {}
    for t in trials:
        for n in t.system_attrs.get("retry_history", []):
            retry_of.setdefault(n, t.number)  # the first retry of n
    rows = []
    for t in trials:
        ua = t.user_attrs
        params = _decode_params(space, {k: v for k, v in t.params.items() if k != "seed"})
        state = t.state.name.lower()
        if t.state == TrialState.FAIL and t.number in retry_of:
            state = "retried"
        rows.append({
            "number": t.number, "state": state, "params": params, "seed": ua.get("seed"),
            "values": list(t.values) if t.values is not None else None,
            "best": ua.get("best"), "best_step": ua.get("best_step"),
            "best_snapshot": ua.get("best_snapshot"), "last": ua.get("last"),
            "time_to_threshold_s": ua.get("time_to_threshold_s"),
            "steps_to_threshold": ua.get("steps_to_threshold"),
            "wall_s": ua.get("wall_s"), "run_dir": ua.get("run_dir"),
            "retry_of": ua.get("retry_of"), "retried_by": retry_of.get(t.number),
            "resumed": ua.get("resumed"), "error": ua.get("error"), "metrics": ua.get("metrics"),
            "intermediate": {str(k): v for k, v in sorted(t.intermediate_values.items())},
        })
    complete = [r for r in rows if r["state"] == "complete"]
    # Configurations: the same parameters (the seed aside) = one group.
    groups = {}
    for r in complete:
        groups.setdefault(json.dumps(r["params"], sort_keys=True), []).append(r)
    group_rows = []
    for key, rs in groups.items():
        g = {"params": json.loads(key), "n": len(rs), "seeds": [r["seed"] for r in rs],
             "trials": [r["number"] for r in rs]}
        for which in ("best", "last"):
            for m in ("success", "collision"):
                xs = [r[which][m] for r in rs if r[which]]
                if xs:
                    g[f"{which}_{m}_mean"], g[f"{which}_{m}_std"] = mean_std(xs)
        times = [r["time_to_threshold_s"] for r in rs if r["time_to_threshold_s"] is not None]
        g["reached_threshold"] = len(times)
        if times:
            g["time_to_threshold_s_mean"], g["time_to_threshold_s_std"] = mean_std(times)
        group_rows.append(g)
    group_rows.sort(key=lambda g: -g.get("best_success_mean", 0))
    multi = len(space["objectives"]) > 1
    best = []
    if complete:
        best = [t.number for t in (study.best_trials if multi else [study.best_trial])]
    counts = {}
    for r in rows:
        counts[r["state"]] = counts.get(r["state"], 0) + 1
    return {"study": study.study_name, "space_hash": study.user_attrs["space_hash"],
            "objectives": space["objectives"], "select": space["select"],
            "validation": space["validation"], "threshold": space["threshold"],
            "budget": space["trials"], "counts": counts, "trials": rows,
            "best_trials": best, "configurations": group_rows}


def _fmt(v, nd=1):
    if v is None:
        return "-"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.{nd}f}"
    return str(v)


def format_table(rep):
    """The report for people."""
    val = rep["validation"]
    out = [f"study {rep['study']} (space {rep['space_hash'][:12]}): objectives "
           f"{', '.join(rep['objectives'])} of the {rep['select']} snapshot, validation "
           f"{val['dataset']} {val['seeds']} x {val['episodes']} from seed {val['seed_base']}; "
           f"budget {rep['budget']}; " +
           ", ".join(f"{n} {k}" for k, n in sorted(rep["counts"].items()))]
    out.append("")
    out.append(f"{'#':>4} {'state':<9} {'seed':>5} {'success%':>8} {'collis%':>8} {'step':>9} "
               f"{'t>=thr s':>8} {'wall s':>7}  params / notes")
    for r in rep["trials"]:
        b = r["best"] or {}
        note = json.dumps(r["params"]) if r["params"] else ""
        if r["retry_of"] is not None:
            note += f" retry of #{r['retry_of']}" + (" (resumed)" if r["resumed"] else "")
        if r["retried_by"] is not None:
            note += f" -> retried as #{r['retried_by']}"
        if r["error"]:
            note += f" error: {r['error'][:80]}"
        out.append(f"{r['number']:>4} {r['state']:<9} {_fmt(r['seed']):>5} "
                   f"{_fmt(b.get('success')):>8} {_fmt(b.get('collision')):>8} "
                   f"{_fmt(r['best_step']):>9} {_fmt(r['time_to_threshold_s'], 0):>8} "
                   f"{_fmt(r['wall_s'], 0):>7}  {note}")
    out.append("")
    if rep["best_trials"]:
        by_number = {r["number"]: r for r in rep["trials"]}
        label = "Pareto-optimal trials" if len(rep["objectives"]) > 1 else "best trial"
        out.append(f"{label}:")
        for n in rep["best_trials"]:
            r = by_number[n]
            out.append(f"  #{n}: values {r['values']}, params {json.dumps(r['params'])}, seed "
                       f"{r['seed']}, snapshot {r['best_snapshot']}")
    else:
        out.append("no complete trial yet")
    out.append("")
    out.append("configurations (mean +- std over seeds; best / last snapshot, validation %):")
    for g in rep["configurations"]:
        out.append(
            f"  n={g['n']} seeds {g['seeds']}: best success {_fmt(g.get('best_success_mean'), 2)}"
            f" +- {_fmt(g.get('best_success_std'), 2)}, collision "
            f"{_fmt(g.get('best_collision_mean'), 2)} +- {_fmt(g.get('best_collision_std'), 2)};"
            f" last success {_fmt(g.get('last_success_mean'), 2)} +- "
            f"{_fmt(g.get('last_success_std'), 2)}; reached {rep['threshold']} %: "
            f"{g['reached_threshold']}/{g['n']}" +
            (f" after {_fmt(g['time_to_threshold_s_mean'], 0)} +- "
             f"{_fmt(g.get('time_to_threshold_s_std'), 0)} s" if g["reached_threshold"] else "") +
            f"  {json.dumps(g['params'])}")
    return "\n".join(out)


def plot(rep, space, path):
    """optimisation history + one slice per parameter (single objective), or the Pareto front."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    done = [r for r in rep["trials"] if r["state"] == "complete"]
    names = list(space["params"])
    multi = len(rep["objectives"]) > 1
    panels = 1 + (0 if multi else len(names))
    fig, axes = plt.subplots(1, panels, figsize=(4.2 * panels, 3.4), squeeze=False)
    ax = axes[0][0]
    if multi:
        best = set(rep["best_trials"])
        for r in done:
            ax.scatter(r["values"][1], r["values"][0], c="C3" if r["number"] in best else "C0", s=18)
        ax.set_xlabel(_AXIS[rep["objectives"][1]])
        ax.set_ylabel(_AXIS[rep["objectives"][0]])
        ax.set_title("trials (red: Pareto front)")
    else:
        xs = [r["number"] for r in done]
        ys = [r["values"][0] for r in done]
        ax.scatter(xs, ys, s=18, label="trial")
        better = min if rep["objectives"][0] in ("collision", "time_to_threshold") else max
        run, best = [], None
        for y in ys:
            best = y if best is None else better(best, y)
            run.append(best)
        ax.step(xs, run, where="post", color="C3", label="best so far")
        ax.set_xlabel("trial")
        ax.set_ylabel(_AXIS[rep["objectives"][0]])
        ax.set_title("optimisation history")
        ax.legend(fontsize=8)
        for i, name in enumerate(names, start=1):
            a = axes[0][i]
            vals = [r["params"].get(name) for r in done]
            if space["params"][name]["type"] == "categorical":
                labels = [json.dumps(c) for c in space["params"][name]["choices"]]
                a.scatter([labels.index(json.dumps(v)) for v in vals], ys, s=18)
                a.set_xticks(range(len(labels)))
                a.set_xticklabels(labels, fontsize=7)
            else:
                a.scatter(vals, ys, s=18)
                if space["params"][name].get("log"):
                    a.set_xscale("log")
            a.set_xlabel(name)
            a.set_title(f"slice: {name}")
    fig.suptitle(f"study {rep['study']}", fontsize=10)
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def write_json(rep, path):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(rep, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)
