#!/usr/bin/python3
"""Cost of the Python bindings over the C++ they call, against baselines measured in the same run
(docs/python.md, "Performance"). Issue 17's goals: evade.ReachEnv.step at most 3 us over the C++
step (BM_EnvStep: step_action + the rich observation), and evade.VecEnv at least 80 % of
BM_VecEnvStep/2's throughput (10 environments, 2 threads).

Usage: PYTHONPATH=build/python scripts/bench_python_env.py [--bench build/bin/evade-bench]
                                                          [--rounds 3] [--seconds 2]

A round runs, back to back: BM_EnvStep, the same loop through evade.ReachEnv (actions
0.3 sin(0.01 t + j), reset when an episode ends), BM_VecEnvStep/2, the same through
evade.VecEnv(10, threads=2). It prints per round the four rates and the two figures of merit:
overhead = 1/python - 1/C++ per step [us] and VecEnv / BM_VecEnvStep. The verdict uses the
medians over rounds. Exit status: 0 both goals met, 1 not met. Run it with the CPUs idle.
"""
import argparse
import json
import statistics
import subprocess
import sys
import time

import numpy as np

import evade


def bench_rate(bench, name, counter, seconds):
    cmd = [bench, f"--benchmark_filter=^{name}$", f"--benchmark_min_time={seconds}",
           "--benchmark_format=json"]
    try:
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    except FileNotFoundError as e:
        sys.exit(f"error: cannot run {e.filename} (build evade-bench, or pass --bench)")
    except subprocess.CalledProcessError as e:
        sys.exit(f"error: '{' '.join(cmd)}' exited with {e.returncode}: {e.stderr.strip()}")
    runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    if len(runs) != 1:
        sys.exit(f"error: expected one {name} run from {bench}, got {len(runs)}")
    return runs[0][counter]


def reach_env_rate(seconds):
    env = evade.ReachEnv(dataset="combined", obs_layout="rich", seed=1)
    env.reset()
    block = 10_000
    t = np.arange(block)[:, None]
    actions = (0.3 * np.sin(0.01 * t + np.arange(6)[None, :])).astype(np.float32)
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        step = env.step
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                env.reset()
        steps += block
    return steps / (time.perf_counter() - t0)


def vec_env_rate(seconds):
    env = evade.VecEnv(num_envs=10, dataset="combined", obs_layout="paper", seed=1, threads=2)
    env.reset()
    block = 1000
    k = np.arange(60)[None, :]
    actions = (0.3 * np.sin(0.01 * np.arange(block)[:, None] + k)).astype(np.float32)
    actions = actions.reshape(block, 10, 6)
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for a in actions:
            env.step(a)
        steps += block * 10
    return steps / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/bin/evade-bench")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=2.0, help="seconds per measurement")
    ap.add_argument("--overhead-goal-us", type=float, default=3.0)
    ap.add_argument("--ratio-goal", type=float, default=0.8)
    args = ap.parse_args()
    if args.rounds < 1:
        sys.exit(f"error: --rounds must be >= 1, got {args.rounds}")

    print(f"{'round':>5} {'BM_EnvStep':>11} {'ReachEnv':>10} {'overhead':>9}"
          f" {'BM_VecEnv/2':>12} {'VecEnv':>10} {'ratio':>6}   (steps/s; us/step)")
    overheads, ratios = [], []
    for r in range(args.rounds):
        cpp_env = bench_rate(args.bench, "BM_EnvStep/real_time", "steps_per_s", args.seconds)
        py_env = reach_env_rate(args.seconds)
        cpp_vec = bench_rate(args.bench, "BM_VecEnvStep/2/real_time", "env_steps_per_s",
                             args.seconds)
        py_vec = vec_env_rate(args.seconds)
        overhead = 1e6 * (1 / py_env - 1 / cpp_env)
        ratio = py_vec / cpp_vec
        overheads.append(overhead)
        ratios.append(ratio)
        print(f"{r + 1:>5} {cpp_env:>11.0f} {py_env:>10.0f} {overhead:>8.2f}u"
              f" {cpp_vec:>12.0f} {py_vec:>10.0f} {ratio:>6.3f}")
    overhead, ratio = statistics.median(overheads), statistics.median(ratios)
    ok_overhead = overhead <= args.overhead_goal_us
    ok_ratio = ratio >= args.ratio_goal
    print(f"median: ReachEnv.step overhead {overhead:.2f} us per step (goal <= "
          f"{args.overhead_goal_us:g}: {'met' if ok_overhead else 'NOT met'}); VecEnv / "
          f"BM_VecEnvStep/2 = {ratio:.3f} (goal >= {args.ratio_goal:g}: "
          f"{'met' if ok_ratio else 'NOT met'})")
    sys.exit(0 if ok_overhead and ok_ratio else 1)


if __name__ == "__main__":
    main()
