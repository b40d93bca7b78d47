#!/usr/bin/python3
"""Evaluates every kept policy export of a training run on validation seeds, to choose the one to
ship. SAC's last policy is not always its best (docs/sac.md), so the trainer keeps each
checkpoint's export as RUN/snapshots/policy_STEPS.safetensors.

Usage: scripts/validate_snapshots.py RUN_DIR [--dataset combined] [--seeds 2] [--episodes 100]
                                     [--seed-base 500000000] [--threads 2] [--from-step 0]
                                     [--perception PROFILE] [--filter PARAMS.json]

Validation seeds start at 500,000,000: never used for training (seeds < 1e9 drive training only
through the config's own seed) nor for the held-out evaluation (1e9 and up). Results are appended
to RUN_DIR/snapshots/validation.txt (already evaluated snapshots are skipped, so the script can run
while training goes on); the best few are printed, ranked by success then fewer collisions.
--filter evaluates each snapshot behind the safety filter (`policy+filter:SNAPSHOT,PARAMS`): for a
run trained with the filter in the loop (config safety_filter).
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile

HEADER = "# snapshot  step  success%  collision%  failure%  (dataset, seeds x episodes, seed base)\n"


def evaluate(evade, path, args):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "eval.json")
        controller = f"policy+filter:{path},{args.filter}" if args.filter else "policy:" + path
        cmd = [evade, "eval", "--controller", controller, "--dataset", args.dataset,
               "--seeds", str(args.seeds), "--episodes", str(args.episodes),
               "--seed-base", str(args.seed_base), "--threads", str(args.threads), "--json", out,
               "--perception", args.perception]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        with open(out) as f:
            s = json.load(f)["summary"]
    return s["success"]["mean"], s["collision"]["mean"], s["failure"]["mean"]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--dataset", default="combined")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed-base", type=int, default=500000000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--from-step", type=int, default=0, help="skip snapshots before this step")
    ap.add_argument("--perception", default="ideal", help="evade eval --perception (default ideal)")
    ap.add_argument("--filter", default="",
                    help="safety filter parameter file: evaluate behind the filter")
    ap.add_argument("--evade", default="build/bin/evade")
    args = ap.parse_args()

    snap_dir = os.path.join(args.run_dir, "snapshots")
    if not os.path.isdir(snap_dir):
        sys.exit(f"validate_snapshots: no snapshots directory in '{args.run_dir}'")
    if args.seed_base >= 1000000000:
        sys.exit(f"validate_snapshots: --seed-base {args.seed_base} is in the held-out range "
                 "(>= 1e9); validation must not use evaluation seeds")
    pattern = re.compile(r"policy_(\d+)\.safetensors$")
    snapshots = sorted((int(m.group(1)), name) for name in os.listdir(snap_dir)
                       if (m := pattern.match(name)))
    if not snapshots:
        sys.exit(f"validate_snapshots: no policy_STEPS.safetensors in '{snap_dir}'")

    table = os.path.join(snap_dir, "validation.txt")
    tag = f"{args.dataset} {args.seeds}x{args.episodes} {args.seed_base}"
    if args.perception != "ideal":  # ideal keeps the tag of the files written before profiles
        tag += f" perception={args.perception}"
    if args.filter:
        if not os.path.isfile(args.filter):
            sys.exit(f"validate_snapshots: --filter '{args.filter}' is not a file")
        tag += f" filter={os.path.basename(args.filter)}"
    done = {}
    if os.path.exists(table):
        with open(table) as f:
            for line in f:
                if line.startswith("#"):
                    continue
                cols = line.split()
                if len(cols) >= 6 and " ".join(cols[5:]) == tag:
                    done[cols[0]] = (int(cols[1]), float(cols[2]), float(cols[3]), float(cols[4]))
    with open(table, "a") as f:
        if f.tell() == 0:
            f.write(HEADER)
        for step, name in snapshots:
            if step < args.from_step or name in done:
                continue
            success, collision, failure = evaluate(args.evade, os.path.join(snap_dir, name), args)
            f.write(f"{name} {step} {success:.2f} {collision:.2f} {failure:.2f} {tag}\n")
            f.flush()
            done[name] = (step, success, collision, failure)
            print(f"{step:>9}  success {success:6.2f} %  collision {collision:6.2f} %", flush=True)

    ranked = sorted(done.items(), key=lambda kv: (-kv[1][1], kv[1][2], -kv[1][0]))
    print(f"best of {len(ranked)} ({tag}):")
    for name, (step, success, collision, failure) in ranked[:5]:
        print(f"  {name}  step {step}  success {success:.2f} %  collision {collision:.2f} %")


if __name__ == "__main__":
    main()
