#!/usr/bin/python3
"""Training curves like the paper's Fig. 6: (a) average cumulative reward, (b) success rate and
(c) episode length over training, each aggregated over the 50 most recent episodes.

Usage: scripts/plot_training.py runs/NAME/metrics.csv OUT.png [--title TEXT]
Needs Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from figure_file import save_png  # noqa: E402


def main():
    args = sys.argv[1:]
    title = None
    if "--title" in args:
        i = args.index("--title")
        title = args[i + 1]
        del args[i : i + 2]
    if len(args) != 2:
        sys.exit(__doc__)
    path, out = args
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if int(r["episodes"]) > 0]
    if not rows:
        sys.exit(f"plot_training: {path} has no rows with finished episodes")
    steps = [int(r["steps"]) / 1e6 for r in rows]
    panels = [
        ("ep_return_mean", "(a) cumulative reward", 1.0),
        ("success_rate", "(b) success rate [%]", 100.0),
        ("ep_length_mean", "(c) episode length [steps]", 1.0),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, (key, label, scale) in zip(axes, panels):
        ax.plot(steps, [float(r[key]) * scale for r in rows], lw=1.2)
        ax.set_xlabel("environment steps [millions]")
        ax.set_title(label, fontsize=10)
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save_png(fig, out)
    print(f"wrote {out} ({len(rows)} rows)")


if __name__ == "__main__":
    main()
