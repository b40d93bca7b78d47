#!/usr/bin/env python3
"""Worst-case stack depth of a Cortex-M image from GCC's -fstack-usage/-fcallgraph-info=su output.

  stack_usage.py --ci-dir DIR [--ci-dir DIR ...] --elf IMAGE.elf --root main [--isr SysTick_Handler ...]
                 [--limit BYTES] [--objdump arm-none-eabi-objdump]

Reads every *.ci file under the DIRs (GCC's call graph with each function's frame size), walks the
call graph from --root and sums frame sizes along the deepest path. Functions without a .ci
node (C library and libgcc routines: memcpy, memset, __aeabi_uldivmod) are taken from the
image's disassembly: their frame is what they push or subtract from sp, their callees their bl
targets (an indirect blx is an error).
Interrupt handlers (--isr) add their own deepest path plus the exception frame with FP context
(26 words + 4 bytes alignment = 108 bytes) on top of the deepest main path. A recursive cycle,
an indirect call or a dynamically sized frame is an error: the bound would not be a bound.
Prints the deepest path and the total; exit 1 if over --limit, 2 on an analysis error.
"""
import argparse
import glob
import os
import re
import subprocess
import sys

EXCEPTION_FRAME = 108  # FP extended frame 26 words + alignment padding word


def parse_ci(paths):
    nodes, edges = {}, {}
    node_re = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
    edge_re = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
    for path in paths:
        with open(path) as f:
            for line in f:
                m = node_re.search(line)
                if m:
                    title, label = m.groups()
                    parts = label.split("\\n")
                    su = re.search(r"(\d+) bytes \(([a-z,]+)\)", label)
                    if su:  # inline functions may be emitted in several files: keep the largest
                        old = nodes.get(title)
                        if old is None or int(su.group(1)) > old[0]:
                            nodes[title] = (int(su.group(1)), su.group(2), parts[0])
                    else:
                        nodes.setdefault(title, None)  # declared only (external)
                    continue
                m = edge_re.search(line)
                if m:
                    edges.setdefault(m.group(1), set()).add(m.group(2))
    return nodes, edges


def functions_from_elf(elf, objdump):
    """Frame size and direct callees of every function, from the image's disassembly."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], check=True,
                         capture_output=True, text=True).stdout
    funcs, current = {}, None
    func_re = re.compile(r"^[0-9a-f]+ <([^>]+)>:$")
    for line in out.splitlines():
        m = func_re.match(line)
        if m:
            current = m.group(1)
            funcs[current] = [0, set(), False]  # frame, callees, indirect call
            continue
        if current is None or "\t" not in line:
            continue
        text = " ".join(line.split("\t")[1:])
        f = funcs[current]
        # bl: a call; b to another function: a tail call (counted on top, conservatively).
        m = re.search(r"\b(bl|b(?:\.[wn])?|b[a-z]{2}(?:\.[wn])?)\s+[0-9a-f]+ <([^>+]+)>", text)
        if m and (m.group(1) == "bl" or m.group(2) != current):
            f[1].add(m.group(2))
        elif re.search(r"\bblx\s+r", text):
            f[2] = True
        m = re.search(r"\b(push|stmdb\s+sp!,)\s*\{([^}]*)\}", text)
        if m:
            f[0] += 4 * count_regs(m.group(2))
        m = re.search(r"\bvpush\s*\{([^}]*)\}", text)
        if m:
            f[0] += 8 * count_regs(m.group(1))  # d registers
        m = re.search(r"\bsub(?:\.w)?\s+sp,\s*(?:sp,\s*)?#(\d+)", text)
        if m:
            f[0] += int(m.group(1))
        m = re.search(r"\[sp, #-(\d+)\]!", text)  # pre-decrement store, e.g. strd ..., [sp, #-16]!
        if m:
            f[0] += int(m.group(1))
    return funcs


def count_regs(reglist):
    n = 0
    for part in reglist.split(","):
        part = part.strip()
        m = re.match(r"([rds])(\d+)-[rds](\d+)", part)
        n += int(m.group(3)) - int(m.group(2)) + 1 if m else 1
    return n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--ci-dir", action="append", required=True, help="directory of .ci files")
    ap.add_argument("--elf", required=True)
    ap.add_argument("--root", required=True, help="entry function (plain name, e.g. main)")
    ap.add_argument("--isr", action="append", default=[], help="interrupt handler name")
    ap.add_argument("--limit", type=int, default=0)
    ap.add_argument("--objdump", default="arm-none-eabi-objdump")
    a = ap.parse_args()

    ci = sorted(p for d in a.ci_dir for p in glob.glob(os.path.join(d, "**", "*.ci"), recursive=True))
    if not ci:
        print(f"stack_usage: error: no .ci files under {a.ci_dir}", file=sys.stderr)
        return 2
    nodes, edges = parse_ci(ci)
    if any(t.startswith("__indirect_call") for e in edges.values() for t in e):
        callers = sorted(s for s, e in edges.items() if any(t.startswith("__indirect_call") for t in e))
        print(f"stack_usage: error: indirect calls in {callers}", file=sys.stderr)
        return 2
    elf_funcs = functions_from_elf(a.elf, a.objdump)
    library = {}  # functions without a .ci node: from the disassembly

    def frame(fn):
        info = nodes.get(fn)
        if info is not None:
            size, kind, _ = info
            if kind != "static":
                raise SystemExit(f"stack_usage: {fn}: frame is {kind}, not static")
            return size
        if fn not in elf_funcs:
            raise SystemExit(f"stack_usage: {fn}: no stack information (not in the image?)")
        size, callees, indirect = elf_funcs[fn]
        if indirect:
            raise SystemExit(f"stack_usage: {fn} (library) makes an indirect call")
        library[fn] = size
        edges.setdefault(fn, set()).update(callees)
        return size

    memo = {}

    def deepest(fn, path):
        if fn in path:
            raise SystemExit("stack_usage: recursion: " + " -> ".join(path + [fn]))
        if fn in memo:
            return memo[fn]
        own = frame(fn)  # first: a library function's callees come from the disassembly
        best = (0, [])
        for callee in sorted(edges.get(fn, ())):
            depth, p = deepest(callee, path + [fn])
            if depth > best[0]:
                best = (depth, p)
        memo[fn] = (own + best[0], [fn] + best[1])
        return memo[fn]

    def pretty(fn):
        info = nodes.get(fn)
        return info[2] if info else fn

    def report(title, fn):
        depth, path = deepest(fn, [])
        print(f"{title}: {depth} bytes")
        for f in path:
            print(f"  {frame(f):6d}  {pretty(f)}")
        return depth

    total = report(f"deepest path from {a.root}", a.root)
    isr_worst = 0
    for isr in a.isr:
        isr_worst = max(isr_worst, report(f"deepest path from {isr}", isr) + EXCEPTION_FRAME)
    if a.isr:
        print(f"interrupt on top: {isr_worst} bytes (handler + {EXCEPTION_FRAME} exception frame)")
    total += isr_worst
    libs = ", ".join(f"{k} {v}" for k, v in sorted(library.items()))
    print(f"library functions (frames from the disassembly): {libs or 'none'}")
    print(f"worst-case stack: {total} bytes" + (f" (limit {a.limit})" if a.limit else ""))
    return 1 if a.limit and total > a.limit else 0


if __name__ == "__main__":
    sys.exit(main())
