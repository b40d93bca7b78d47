#!/usr/bin/python3
"""Draws recorded episodes like the paper's Fig. 5: one 3D panel per motion type with the
obstacle path (red), the end-effector path (green) and the target (yellow).

Usage: scripts/plot_episodes.py RECORD_DIR OUT.png
RECORD_DIR is what `evade eval --record DIR` wrote (one CSV per episode, named
seed<S>_ep<K>_<type>_<outcome>.csv). The first episode of each motion type is drawn.
Needs Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from figure_file import save_png  # noqa: E402

TYPES = ["linear-constant", "linear-triangular", "circular", "elliptical", "helical"]


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path}: no rows")
    col = lambda k: [float(r[k]) for r in rows]  # noqa: E731
    return {k: col(k) for k in rows[0].keys()}


def draw_episode(ax, d, title, legend=False):
    """One recorded episode on a 3D axis: obstacle path, end-effector path, target."""
    ax.plot(d["obstacle_x"], d["obstacle_y"], d["obstacle_z"], color="red", lw=1, label="obstacle")
    ax.plot(d["ee_x"], d["ee_y"], d["ee_z"], color="green", lw=2, label="end effector")
    ax.scatter(d["target_x"][:1], d["target_y"][:1], d["target_z"][:1], color="gold", s=80, label="target")
    ax.scatter(d["obstacle_x"][-1:], d["obstacle_y"][-1:], d["obstacle_z"][-1:], color="black", s=40)
    ax.set_title(title, fontsize=9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    if legend:
        ax.legend(fontsize=7, loc="upper left")


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    record_dir, out = sys.argv[1], sys.argv[2]
    files = sorted(os.listdir(record_dir))
    chosen = []
    for t in TYPES:
        match = [f for f in files if f"_{t}_" in f and f.endswith(".csv")]
        if match:
            chosen.append((t, match[0]))
    if not chosen:
        sys.exit(f"plot_episodes: no episode CSVs in {record_dir}")
    fig = plt.figure(figsize=(4.2 * len(chosen), 4.8))
    for i, (t, name) in enumerate(chosen):
        d = load(os.path.join(record_dir, name))
        ax = fig.add_subplot(1, len(chosen), i + 1, projection="3d")
        outcome = name.rsplit("_", 1)[-1].removesuffix(".csv")
        draw_episode(ax, d, f"{t}\n({outcome}, {len(d['step']) - 1} steps)", legend=i == 0)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.88, bottom=0.05, wspace=0.15)
    save_png(fig, out)
    print(f"wrote {out} ({len(chosen)} panels)")


if __name__ == "__main__":
    main()
