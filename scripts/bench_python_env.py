#!/usr/bin/python3
"""Cost of the Python bindings over the C++ they call, against baselines measured in the same run
(docs/python.md, "Performance"). Issue 17's goals: evade.ReachEnv.step at most 3 us over the C++
step (BM_EnvStep: step_action + the rich observation), and evade.VecEnv at least 80 % of
BM_VecEnvStep/2's throughput (10 environments, 2 threads).

Usage: PYTHONPATH=build/python scripts/bench_python_env.py [--bench build/bin/evade-bench]
                                                          [--rounds 3] [--seconds 2] [--cpu 0]

A round runs, back to back: BM_EnvStep and the same loop through evade.ReachEnv (actions
0.3 sin(0.01 t + j), reset when an episode ends), both pinned to one CPU (--cpu: vCPUs can
differ in speed by 1.5x for minutes), then BM_VecEnvStep/2 and the same through
evade.VecEnv(10, threads=2) on all CPUs. It prints per round the four figures and the two of
merit: overhead = CPU time per ReachEnv.step - BM_EnvStep's CPU time per step [us] (CPU time:
single-threaded loops are then less sensitive to other load than by wall time) and the
wall-clock throughput ratio VecEnv / BM_VecEnvStep/2. Each round's single-environment figures
are medians of 4 back-to-back parts; the overhead verdict uses the fastest part of each side
over all rounds (other load only adds time), the ratio verdict the median over rounds.
Exit status: 0 both goals met, 1 not met. Run it with the CPUs idle.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import evade


def bench_runs(bench, name, seconds, repetitions=1):
    cmd = [bench, f"--benchmark_filter=^{name}$", f"--benchmark_min_time={seconds}",
           f"--benchmark_repetitions={repetitions}", "--benchmark_format=json"]
    try:
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    except FileNotFoundError as e:
        sys.exit(f"error: cannot run {e.filename} (build evade-bench, or pass --bench)")
    except subprocess.CalledProcessError as e:
        sys.exit(f"error: '{' '.join(cmd)}' exited with {e.returncode}: {e.stderr.strip()}")
    runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    if len(runs) != repetitions:
        sys.exit(f"error: expected {repetitions} {name} runs from {bench}, got {len(runs)}")
    return runs


def cpu_us_per_iteration(run):
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[run.get("time_unit", "ns")]
    return run["cpu_time"] * scale


def reach_env_cpu_us(seconds, chunks):
    """CPU time per ReachEnv.step [us] of each of `chunks` back-to-back parts of the run
    (single-threaded, so other load on the machine costs it less than wall time would)."""
    env = evade.ReachEnv(dataset="combined", obs_layout="rich", seed=1)
    env.reset()
    block = 2000
    t = np.arange(block)[:, None]
    actions = (0.3 * np.sin(0.01 * t + np.arange(6)[None, :])).astype(np.float32)
    result = []
    for _ in range(chunks):
        steps, t0, c0 = 0, time.perf_counter(), time.process_time()
        while time.perf_counter() - t0 < seconds / chunks:
            step = env.step
            for a in actions:
                _, _, terminated, truncated, _ = step(a)
                if terminated or truncated:
                    env.reset()
            steps += block
        result.append(1e6 * (time.process_time() - c0) / steps)
    return result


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
    ap.add_argument("--cpu", type=int, default=0,
                    help="CPU both single-environment loops are pinned to (vCPUs may differ in "
                         "speed for minutes, so the two sides must share one)")
    ap.add_argument("--overhead-goal-us", type=float, default=3.0)
    ap.add_argument("--ratio-goal", type=float, default=0.8)
    args = ap.parse_args()
    if args.rounds < 1:
        sys.exit(f"error: --rounds must be >= 1, got {args.rounds}")

    print(f"{'round':>5} {'BM_EnvStep':>11} {'ReachEnv':>9} {'overhead':>9}"
          f" {'BM_VecEnv/2':>12} {'VecEnv':>10} {'ratio':>6}")
    print(f"{'':>5} {'cpu us/step':>11} {'cpu us':>9} {'us/step':>9} {'steps/s':>12}"
          f" {'steps/s':>10}")
    all_cpus = os.sched_getaffinity(0)
    if args.cpu not in all_cpus:
        sys.exit(f"error: --cpu {args.cpu} is not one of this process's CPUs {sorted(all_cpus)}")
    overheads, ratios, cpp_all, py_all = [], [], [], []
    chunks = 4
    for r in range(args.rounds):
        os.sched_setaffinity(0, {args.cpu})  # this process and evade-bench (inherited)
        cpp = [cpu_us_per_iteration(run) for run in
               bench_runs(args.bench, "BM_EnvStep/real_time", args.seconds / chunks, chunks)]
        py = reach_env_cpu_us(args.seconds, chunks)
        cpp_all += cpp
        py_all += py
        cpp_env, py_env = statistics.median(cpp), statistics.median(py)
        os.sched_setaffinity(0, all_cpus)  # the vectorised loops use two threads
        cpp_vec = bench_runs(args.bench, "BM_VecEnvStep/2/real_time", args.seconds)[0]
        cpp_vec = cpp_vec["env_steps_per_s"]
        py_vec = vec_env_rate(args.seconds)
        overhead = py_env - cpp_env
        ratio = py_vec / cpp_vec
        overheads.append(overhead)
        ratios.append(ratio)
        print(f"{r + 1:>5} {cpp_env:>11.2f} {py_env:>9.2f} {overhead:>9.2f}"
              f" {cpp_vec:>12.0f} {py_vec:>10.0f} {ratio:>6.3f}")
    # Load from elsewhere only adds time: the fastest parts are the best estimate of each cost.
    best = min(py_all) - min(cpp_all)
    print(f"fastest parts: BM_EnvStep {min(cpp_all):.2f} us, ReachEnv.step {min(py_all):.2f} us "
          f"-> overhead {best:.2f} us per step; median of rounds {statistics.median(overheads):.2f} us")
    overhead, ratio = best, statistics.median(ratios)
    ok_overhead = overhead <= args.overhead_goal_us
    ok_ratio = ratio >= args.ratio_goal
    print(f"verdict: ReachEnv.step overhead {overhead:.2f} us per step (goal <= "
          f"{args.overhead_goal_us:g}: {'met' if ok_overhead else 'NOT met'}); VecEnv / "
          f"BM_VecEnvStep/2 = {ratio:.3f} (goal >= {args.ratio_goal:g}: "
          f"{'met' if ok_ratio else 'NOT met'})")
    sys.exit(0 if ok_overhead and ok_ratio else 1)


if __name__ == "__main__":
    main()
