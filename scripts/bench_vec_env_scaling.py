#!/usr/bin/python3
"""Measures how the vectorised environment scales from one thread to two, against baselines
measured in the same run (docs/benchmark_env.md). Issue 3's goal: BM_VecEnvStep/2 >= 1.8x
BM_VecEnvStep/1.

Usage: scripts/bench_vec_env_scaling.py [--bench build/bin/evade-bench] [--rounds 5]
                                        [--min-time 0.5] [--cpus 0,1] [--goal 1.8]

A round runs, back to back: BM_VecEnvStep/1 pinned to each of the two CPUs, BM_VecEnvStep/2
pinned to both, then BM_VecEnvStep/1 on each CPU again. The single-CPU figures printed are the
means of the runs before and after the 2-thread one. Per round it prints env steps/s and three
ratios of the 2-thread figure:
  vs fast  : over the faster single-CPU figure (the conservative speedup),
  vs mean  : over the mean of the two single-CPU figures (the speedup on equal cores),
  vs sum   : over their sum (the pool's efficiency; 1.0 is perfect scaling).
On a virtual machine one vCPU can run ~1.5x slower than the other for minutes at a time, and
the speeds change without notice. A round is flagged "unequal" when its four single-CPU runs
differ by more than 10 % (so a change during the round is caught too). The verdict uses the
median "vs fast" ratio of the rounds that are not flagged, or says none were usable. Exit
status: 0 goal met, 1 not met, 2 no usable round. Run it with nothing else busy on the CPUs.
"""
import argparse
import json
import statistics
import subprocess
import sys


def steps_per_s(bench, cpus, threads, min_time):
    cmd = ["taskset", "-c", cpus, bench, f"--benchmark_filter=BM_VecEnvStep/{threads}/",
           f"--benchmark_min_time={min_time}", "--benchmark_format=json"]
    try:
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    except FileNotFoundError as e:
        sys.exit(f"error: cannot run {e.filename} (build evade-bench, or pass --bench)")
    except subprocess.CalledProcessError as e:
        sys.exit(f"error: '{' '.join(cmd)}' exited with {e.returncode}: {e.stderr.strip()}")
    runs = [b for b in json.loads(out)["benchmarks"] if b.get("run_type") == "iteration"]
    if len(runs) != 1:
        sys.exit(f"error: expected one BM_VecEnvStep/{threads} run from {bench}, got {len(runs)}")
    return runs[0]["env_steps_per_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default="build/bin/evade-bench")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--min-time", type=float, default=0.5, help="seconds per benchmark run")
    ap.add_argument("--cpus", default="0,1", help="the two CPUs to use, as A,B")
    ap.add_argument("--goal", type=float, default=1.8)
    args = ap.parse_args()
    cpus = args.cpus.split(",")
    if len(cpus) != 2 or not all(c.isdigit() for c in cpus) or cpus[0] == cpus[1]:
        sys.exit(f"error: --cpus must name two different CPUs as A,B, got '{args.cpus}'")
    if args.rounds < 1:
        sys.exit(f"error: --rounds must be >= 1, got {args.rounds}")

    print(f"{'round':>5} {'1T cpu' + cpus[0]:>10} {'1T cpu' + cpus[1]:>10} {'2T':>10}"
          f" {'vs fast':>8} {'vs mean':>8} {'vs sum':>7}")
    equal_rounds = []
    for r in range(args.rounds):
        singles = [steps_per_s(args.bench, c, 1, args.min_time) for c in cpus]
        two = steps_per_s(args.bench, args.cpus, 2, args.min_time)
        singles += [steps_per_s(args.bench, c, 1, args.min_time) for c in cpus]
        a, b = (singles[0] + singles[2]) / 2, (singles[1] + singles[3]) / 2
        fast, mean = max(a, b), (a + b) / 2
        equal = max(singles) <= 1.1 * min(singles)
        if equal:
            equal_rounds.append(two / fast)
        print(f"{r + 1:>5} {a / 1e3:>9.1f}k {b / 1e3:>9.1f}k {two / 1e3:>9.1f}k"
              f" {two / fast:>7.2f}x {two / mean:>7.2f}x {two / (a + b):>7.2f}"
              + ("" if equal else "  (unequal vCPUs)"), flush=True)

    if not equal_rounds:
        print(f"verdict: no round had equal CPUs; the {args.goal}x goal cannot be judged here")
        return 2
    med = statistics.median(equal_rounds)
    status = "met" if med >= args.goal else "NOT met"
    print(f"verdict: median 2-thread speedup over the faster CPU, {len(equal_rounds)} equal-CPU "
          f"round(s): {med:.2f}x; goal >= {args.goal}x {status}")
    return 0 if med >= args.goal else 1


if __name__ == "__main__":
    sys.exit(main())
