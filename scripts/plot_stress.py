#!/usr/bin/env python3
"""The degradation plot of `evade stress --json`: success and collision rate against perception
latency, one line per measurement rate, one column of panels per dropout; the stress-range cells
(obstacle speed x 1.25, radius up to 0.10 m) as a small table beneath.

    scripts/plot_stress.py stress.json stress.png
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: plot_stress.py STRESS.json OUT.png")
    with open(argv[1]) as f:
        doc = json.load(f)
    grid = [c for c in doc["cells"] if c["ranges"] == "benchmark"]
    stress = [c for c in doc["cells"] if c["ranges"] == "stress"]
    dropouts = sorted({c["perception"]["dropout"] for c in grid})
    rates = sorted({c["perception"]["rate_hz"] for c in grid}, reverse=True)
    fig, axes = plt.subplots(2, len(dropouts), figsize=(5.2 * len(dropouts), 7.4), sharex=True,
                             squeeze=False)
    for col, dropout in enumerate(dropouts):
        for rate in rates:
            cells = sorted((c for c in grid if c["perception"]["rate_hz"] == rate and
                            c["perception"]["dropout"] == dropout),
                           key=lambda c: c["perception"]["latency_s"])
            lat = [1000 * c["perception"]["latency_s"] for c in cells]
            for row, key in enumerate(("success", "collision")):
                mean = [c[key]["mean"] for c in cells]
                std = [c[key]["std"] for c in cells]
                axes[row][col].errorbar(lat, mean, yerr=std, marker="o", capsize=3,
                                        label=f"{rate:g} Hz")
        axes[0][col].set_title(f"dropout {100 * dropout:g} %")
        axes[0][col].set_ylabel("success (%)")
        axes[1][col].set_ylabel("collision (%)")
        axes[1][col].set_xlabel("perception latency (ms)")
        for row in range(2):
            axes[row][col].grid(alpha=0.3)
            axes[row][col].legend(title="measurement rate")
    note = "stress ranges (speed x1.25, radius <= 0.10 m): " + "; ".join(
        f"{c['perception']['spec']} {c['success']['mean']:.1f} / {c['collision']['mean']:.1f}"
        for c in stress) + " (success / collision %)"
    fig.suptitle(f"{doc['controller']} on {doc['dataset']}, benchmark v{doc['benchmark_version']}, "
                 f"{doc['seeds']} x {doc['episodes_per_seed']} episodes per point (mean ± std "
                 f"over seeds)", fontsize=10)
    fig.text(0.5, 0.01, note, ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 0.97))
    tmp = argv[2] + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, argv[2])  # no half-written plot


if __name__ == "__main__":
    main(sys.argv)
