#!/usr/bin/env python3
"""Where a Cortex-M image's instructions go: executed instructions per function and per source line.

  qemu_line_profile.py --elf IMAGE.elf [--machine mps2-an500] [--function SUBSTR ...] [--top N]
                       [--trace FILE] [--qemu qemu-system-arm] [--addr2line arm-none-eabi-addr2line]

Runs the image in QEMU (-icount shift=0, semihosting, as the firmware_m7_qemu test does) with
`-d in_asm,exec,nochain`: every translated block is logged once with its instructions and every
execution of a block once, so each instruction's execution count is exact. The counts are then
attributed with addr2line -i to the innermost inlined function and source line (an -O3 image
inlines the whole planner into one symbol, so a per-symbol count says little). --function keeps
only the blocks of the symbols whose (mangled) name contains one of the substrings (e.g.
rollout, fit_harmonic). The trace is large (~1 GB for the check image); it is written to
--trace (default: a temporary file, removed). Instruction counts do not depend on the host's load.
Used for docs/safety_filter.md ("Session 14"): divide by the cycles the image runs to get a
per-cycle figure.
"""
import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile


def run_trace(args, trace):
    cmd = [args.qemu, "-M", args.machine, "-display", "none", "-monitor", "none", "-serial", "none",
           "-icount", "shift=0", "-semihosting-config", "enable=on,target=native", "-kernel",
           args.elf, "-d", "in_asm,exec,nochain", "-D", trace]
    result = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            timeout=1200)
    if not os.path.exists(trace) or os.path.getsize(trace) == 0:
        sys.exit(f"qemu_line_profile: QEMU wrote no trace ({' '.join(cmd)}): {result.stderr[-500:]}")


def count_instructions(trace, functions):
    """Execution count per guest instruction address."""
    blocks = {}  # host address of a translated block -> (symbol, guest addresses)
    counts = collections.Counter()
    symbol, pcs = None, []
    with open(trace, errors="replace") as f:
        for line in f:
            if line.startswith("IN: "):
                symbol, pcs = line[4:].strip(), []
            elif symbol is not None and line.startswith("0x"):
                pcs.append(int(line[2:10], 16))
            elif line.startswith("Trace"):
                host = line.split()[2]
                if symbol is not None:
                    blocks[host] = (symbol, pcs)
                    symbol = None
                block = blocks.get(host)
                if block and (not functions or any(s in block[0] for s in functions)):
                    for pc in block[1]:
                        counts[pc] += 1
    return counts


def inlined_locations(addr2line, elf, addresses):
    """Innermost (function, file:line) of each address."""
    proc = subprocess.run([addr2line, "-i", "-f", "-C", "-a", "-e", elf],
                          input="\n".join(f"{a:x}" for a in addresses), capture_output=True,
                          text=True, check=True)
    where, current, chain = {}, None, []
    for line in proc.stdout.splitlines() + ["0x0"]:
        if re.fullmatch(r"0x[0-9a-f]+", line):
            if current is not None and len(chain) >= 2:
                where[current] = (re.sub(r"\(.*", "", chain[0]), os.path.basename(chain[1]))
            current, chain = int(line, 16), []
        else:
            chain.append(line)
    return where


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--elf", required=True)
    ap.add_argument("--machine", default="mps2-an500")
    ap.add_argument("--function", action="append", default=[])
    ap.add_argument("--top", type=int, default=30)
    ap.add_argument("--trace")
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--addr2line", default="arm-none-eabi-addr2line")
    args = ap.parse_args()
    if not os.path.isfile(args.elf):
        sys.exit(f"qemu_line_profile: --elf {args.elf}: no such file")
    if args.trace:
        trace = args.trace
    else:
        with tempfile.NamedTemporaryFile(suffix=".qemu.log", delete=False) as f:
            trace = f.name
    try:
        run_trace(args, trace)
        counts = count_instructions(trace, args.function)
    finally:
        if not args.trace and os.path.exists(trace):
            os.remove(trace)
    if not counts:
        sys.exit("qemu_line_profile: no instruction executed in the selected functions")
    where = inlined_locations(args.addr2line, args.elf, sorted(counts))
    by_function, by_line = collections.Counter(), collections.Counter()
    for pc, n in counts.items():
        function, line = where.get(pc, ("?", "?"))
        by_function[function] += n
        by_line[f"{line}  {function[:60]}"] += n
    total = sum(counts.values())
    print(f"{total} instructions executed" + (f" in {', '.join(args.function)}" if args.function else ""))
    for title, table in (("per inlined function", by_function), ("per source line", by_line)):
        print(f"\n{title}:")
        for key, n in table.most_common(args.top):
            print(f"{n:12d} {100.0 * n / total:5.1f} %  {key}")


if __name__ == "__main__":
    main()
