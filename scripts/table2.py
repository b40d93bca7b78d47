#!/usr/bin/python3
"""Reproduces the paper's Table II under benchmark version 2: every controller on every dataset
through `evade eval`, one JSON report per run, then a Markdown table next to the paper's numbers,
and a fault-injection table (combined dataset) of the policy with and without the supervisor.

Usage: scripts/table2.py [--seeds 10] [--episodes 100] [--seed-base 1000000000]
                         [--out docs/results] [--model models/policy.safetensors]
                         [--filter models/safety_filter.json]
                         [--planning-filter models/safety_filter_planning.json]
                         [--supervisor ARGS] [--oracle]
                         [--no-faults] [--threads 2]

Rows: the shipped policy (`policy:`), the policy under the safety filter (`policy+filter:`) in
its projection and its planning mode (docs/safety_filter.md), the
Ceres-fitted APF of each dataset (`apf:models/apf_DATASET.json`), the scripted no-avoidance servo,
and with --oracle the privileged planner (`oracle`, slow). Collisions are given with their
moving / standstill split (benchmark v2, item 3). `policy+apf:` is not a Table II row: with no
fault it is the policy, episode for episode (docs/supervisor.md); the fault table shows what it
is for. Writes OUT/DATASET_ROW.json, OUT/faults_KIND_ROW.json and OUT/table2.md.
"""
import argparse
import json
import os
import subprocess
import sys

DATASETS = ["1d", "2d", "3d", "combined"]
# The paper's Table II (success, collision, failure; mean and std over 10 seeds).
PAPER = {
    "APF (paper)": {
        "1d": [(57.10, 3.28), (39.90, 3.18), (3.00, 1.41)],
        "2d": [(71.70, 2.58), (28.30, 2.58), (0.00, 0.00)],
        "3d": [(74.10, 4.12), (25.90, 4.12), (0.00, 0.00)],
        "combined": [(57.50, 2.37), (42.20, 2.70), (0.67, 0.30)],
    },
    "RL (paper)": {
        "1d": [(75.50, 1.96), (19.70, 2.49), (4.70, 1.16)],
        "2d": [(96.30, 1.06), (3.60, 1.17), (0.10, 0.32)],
        "3d": [(86.80, 2.25), (12.90, 2.47), (0.30, 0.67)],
        "combined": [(84.70, 2.41), (13.40, 2.76), (1.90, 1.45)],
    },
}


FAULTS = ["policy-nan", "policy-range", "obstacle-stale", "obstacle-frozen", "joints-stale",
          "joints-frozen"]
METRICS = ["success", "collision", "failure", "episode length"]


def run(evade, spec, dataset, args, out, extra=()):
    cmd = [evade, "eval", "--controller", spec, "--dataset", dataset, "--seeds", str(args.seeds),
           "--episodes", str(args.episodes), "--seed-base", str(args.seed_base),
           "--threads", str(args.threads), "--json", out, *extra]
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        s = json.load(f)["summary"]
    # success, collision (+ moving, standstill means), failure, episode length
    return [(s["success"]["mean"], s["success"]["std"]),
            (s["collision"]["mean"], s["collision"]["std"], s["collision_moving"]["mean"],
             s["collision_standstill"]["mean"]),
            (s["failure"]["mean"], s["failure"]["std"]),
            (s["episode_length"]["mean"], s["episode_length"]["std"])]


def cell(v):
    text = f"{v[0]:.2f} ± {v[1]:.2f}"
    return text + (f" ({v[2]:.2f} / {v[3]:.2f})" if len(v) == 4 else "")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed-base", type=int, default=1000000000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="docs/results")
    ap.add_argument("--model", default="models/policy.safetensors")
    ap.add_argument("--supervisor", default="", help="extra policy+apf arguments, e.g. clearance=0.05,hold=10")
    ap.add_argument("--filter", default="models/safety_filter.json", help="safety filter parameter file")
    ap.add_argument("--planning-filter", default="models/safety_filter_planning.json",
                    help="safety filter parameter file of the planning-mode row")
    ap.add_argument("--oracle", action="store_true", help="add the oracle row (slow)")
    ap.add_argument("--no-faults", action="store_true", help="skip the fault-injection table")
    ap.add_argument("--evade", default="build/bin/evade")
    args = ap.parse_args()
    if not os.path.exists(args.evade):
        sys.exit(f"table2: {args.evade} not found (build first: scripts/build.sh)")
    os.makedirs(args.out, exist_ok=True)
    fallback = "models/apf_combined.json" + ("," + args.supervisor if args.supervisor else "")
    # (row name, file tag, controller spec for a dataset)
    rows = [
        ("RL (ours, `policy:`)", "policy", lambda d: f"policy:{args.model}"),
        ("RL + safety filter (`policy+filter:`)", "policy_filter",
         lambda d: f"policy+filter:{args.model},{args.filter}"),
        ("Ceres APF (`apf:models/apf_DATASET.json`)", "apf", lambda d: f"apf:models/apf_{d}.json"),
        ("scripted servo (no avoidance)", "scripted", lambda d: "scripted"),
        ("RL + safety filter, planning mode (`policy+filter:`)", "policy_filter_planning",
         lambda d: f"policy+filter:{args.model},{args.planning_filter}"),
    ]
    if args.oracle:
        rows.append(("oracle (privileged planner, `oracle`)", "oracle", lambda d: "oracle"))
    results = {}
    for name, tag, spec in rows:
        results[name] = {d: run(args.evade, spec(d), d, args, os.path.join(args.out, f"{d}_{tag}.json"))
                         for d in DATASETS}
    lines = [f"Benchmark version 2. Protocol: {args.seeds} seeds x {args.episodes} episodes per dataset, "
             f"seeds from {args.seed_base}; mean ± sample std over seeds (%); collision (moving / "
             "standstill); episode length in steps. The paper's rows are its Table II (version-1 rules).",
             ""]
    lines.append("| controller | metric | 1D | 2D | 3D | combined |")
    lines.append("|---|---|---|---|---|---|")
    order = ["APF (paper)", rows[2][0], "RL (paper)", rows[0][0], rows[1][0], rows[4][0], rows[3][0]] + \
        [r[0] for r in rows[5:]]
    for name in order:
        src = PAPER.get(name) or results[name]
        n = 4 if name in results else 3
        for i, m in enumerate(METRICS[:n]):
            lines.append(f"| {name if i == 0 else ''} | {m} | " + " | ".join(cell(src[d][i]) for d in DATASETS) + " |")
    if not args.no_faults:
        # What the supervisor is for: each fault (1 burst/s of 0.2 s) on the combined dataset.
        lines += ["", "Fault injection (`--faults KIND`, 1 burst/s x 20 cycles), combined dataset: "
                  "collision % (moving / standstill) and success %.", "",
                  "| fault | `policy:` collision | `policy+apf:` collision | `policy:` success | "
                  "`policy+apf:` success |", "|---|---|---|---|---|"]
        for kind in FAULTS:
            raw = run(args.evade, f"policy:{args.model}", "combined", args,
                      os.path.join(args.out, f"faults_{kind}_policy.json"), ["--faults", kind])
            sup = run(args.evade, f"policy+apf:{args.model},{fallback}", "combined", args,
                      os.path.join(args.out, f"faults_{kind}_policy_apf.json"), ["--faults", kind])
            lines.append(f"| {kind} | {cell(raw[1])} | {cell(sup[1])} | {cell(raw[0])} | {cell(sup[0])} |")
    text = "\n".join(lines) + "\n"
    path = os.path.join(args.out, "table2.md")
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)
    print(text)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
