#!/usr/bin/env python3
"""Generated policy against Eigen, from ONE interleaved, pinned evade-bench run.

    scripts/bench_policy_ratios.py [--bench build/bin/evade-bench] [--cpu 0] [--repetitions 10]

Runs BM_PolicyGenerated/* (strict, fma, int8) and BM_PolicyEigen in one process pinned to one CPU
(taskset -c CPU) with --benchmark_enable_random_interleaving=true, so every repetition of every
benchmark is spread over the same stretch of time and load, and prints each generated variant's
CPU time and its ratio to Eigen: the ratio of the medians, and the range of the per-repetition
ratios (repetition k of a variant against repetition k of Eigen). The CPU model (lscpu) is printed
with the figures. Exit status 2 with "bench_policy_ratios: error: ..." if the benchmark binary is
missing, fails, or reports no BM_PolicyEigen.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys


def fail(message):
    print(f"bench_policy_ratios: error: {message}", file=sys.stderr)
    sys.exit(2)


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return "unknown (lscpu failed)"
    fields = dict(line.split(":", 1) for line in out.splitlines() if ":" in line)
    name = fields.get("Model name", "unknown").strip()
    cpus = fields.get("CPU(s)", "?").strip()
    return f"{name}, {cpus} CPUs"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bench", default=os.path.join(here, "..", "build", "bin", "evade-bench"))
    parser.add_argument("--cpu", type=int, default=0, help="CPU to pin to (taskset -c)")
    parser.add_argument("--repetitions", type=int, default=10)
    parser.add_argument("--min-time", default="0.2", help="--benchmark_min_time per repetition [s]")
    parser.add_argument("--filter", default="^BM_Policy(Generated/|Eigen$)",
                        help="benchmarks to run (must include BM_PolicyEigen)")
    args = parser.parse_args()
    if not os.access(args.bench, os.X_OK):
        fail(f"'{args.bench}' is not an executable (build the target evade-bench)")
    if args.repetitions < 2:
        fail(f"--repetitions {args.repetitions}: need at least 2")

    command = ["taskset", "-c", str(args.cpu), args.bench, f"--benchmark_filter={args.filter}",
               f"--benchmark_repetitions={args.repetitions}",
               "--benchmark_enable_random_interleaving=true",
               f"--benchmark_min_time={args.min_time}", "--benchmark_format=json"]
    run = subprocess.run(command, capture_output=True, text=True)
    if run.returncode != 0:
        fail(f"{' '.join(command)} exited with {run.returncode}: {run.stderr.strip()[-500:]}")
    report = json.loads(run.stdout)

    times = {}  # name -> CPU time per repetition [ns], in repetition order
    for b in report["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        unit = {"ns": 1.0, "us": 1e3, "ms": 1e6}[b.get("time_unit", "ns")]
        times.setdefault(b["run_name"], []).append((b.get("repetition_index", 0),
                                                    b["cpu_time"] * unit))
    times = {name: [t for _, t in sorted(v)] for name, v in times.items()}
    if "BM_PolicyEigen" not in times:
        fail("the run reported no BM_PolicyEigen (check --filter)")
    eigen = times["BM_PolicyEigen"]
    eigen_median = statistics.median(eigen)

    ctx = report.get("context", {})
    print(f"CPU: {cpu_model()}; pinned to CPU {args.cpu}; {args.repetitions} repetitions, "
          f"random interleaving; {ctx.get('date', '')} (Google Benchmark library: "
          f"{ctx.get('library_build_type', '?')} build)")
    print(f"load average at the start: {ctx.get('load_avg', '?')}")
    print(f"{'benchmark':34s} {'median CPU us':>14s} {'min..max us':>17s} "
          f"{'ratio to Eigen':>15s} {'per-rep ratios':>16s}")
    for name in sorted(times):
        t = times[name]
        median = statistics.median(t)
        line = f"{name:34s} {median / 1e3:14.3f} {min(t) / 1e3:8.3f}..{max(t) / 1e3:7.3f}"
        if name != "BM_PolicyEigen":
            pairs = [a / b for a, b in zip(t, eigen)]
            line += f" {median / eigen_median:15.3f} {min(pairs):8.3f}..{max(pairs):6.3f}"
        print(line)


if __name__ == "__main__":
    main()
