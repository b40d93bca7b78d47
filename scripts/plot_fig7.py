#!/usr/bin/python3
"""Paths planned by two controllers on the same episodes, like the paper's Fig. 7: one row per
controller (e.g. APF on top, RL below), one column per record directory (e.g. 1D, 2D, 3D).

Usage: scripts/plot_fig7.py OUT.png LABEL_A LABEL_B DIR_A1 DIR_B1 [DIR_A2 DIR_B2 ...]
Each DIR is what `evade eval --record DIR` wrote; a column pairs DIR_Ak with DIR_Bk, which must
come from the same dataset, seed base and episode count, so the same file prefix
(seed<S>_ep<K>_<type>_) is the same episode. The first episode present in both is drawn, preferring
one where the two controllers' outcomes differ. Needs Debian's python3-matplotlib.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from figure_file import save_png  # noqa: E402
from plot_episodes import draw_episode, load  # noqa: E402


def episodes(d):
    """prefix (seed, episode, type) -> file name, for every episode CSV in d."""
    out = {}
    for name in sorted(os.listdir(d)):
        if name.endswith(".csv"):
            out[name.rsplit("_", 1)[0]] = name
    if not out:
        sys.exit(f"plot_fig7: no episode CSVs in {d}")
    return out


def outcome(name):
    return name.rsplit("_", 1)[-1].removesuffix(".csv")


def main():
    args = sys.argv[1:]
    if len(args) < 5 or len(args) % 2 == 0:
        sys.exit(__doc__)
    out, labels, dirs = args[0], args[1:3], args[3:]
    columns = [(dirs[i], dirs[i + 1]) for i in range(0, len(dirs), 2)]
    fig = plt.figure(figsize=(4.4 * len(columns), 8.4))
    for c, (da, db) in enumerate(columns):
        ea, eb = episodes(da), episodes(db)
        common = [p for p in ea if p in eb]
        if not common:
            sys.exit(f"plot_fig7: {da} and {db} share no episode")
        differ = [p for p in common if outcome(ea[p]) != outcome(eb[p])]
        prefix = (differ or common)[0]
        kind = prefix.split("_", 2)[2]
        for r, (d, e, label) in enumerate([(da, ea, labels[0]), (db, eb, labels[1])]):
            data = load(os.path.join(d, e[prefix]))
            ax = fig.add_subplot(2, len(columns), r * len(columns) + c + 1, projection="3d")
            title = f"{label}: {kind}\n({outcome(e[prefix])}, {len(data['step']) - 1} steps)"
            draw_episode(ax, data, title, legend=r == 0 and c == 0)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.93, bottom=0.04, wspace=0.12, hspace=0.2)
    save_png(fig, out)
    print(f"wrote {out} ({len(columns)} columns)")


if __name__ == "__main__":
    main()
