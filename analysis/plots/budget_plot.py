#!/usr/bin/env python3
"""Stacked error-budget figure of `navmc budget`: budget.csv (t_s, total, one column per source
group: variance of the horizontal position error, m^2) -> PNG. Usage: budget_plot.py CSV PNG."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def main(csv_path, png_path):
    with open(csv_path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(csv_path, delimiter=",", skiprows=1, ndmin=2)
    t, total, parts = data[:, 0], data[:, 1], data[:, 2:]
    names = header[2:]
    order = np.argsort(-parts.max(axis=0))
    keep = order[:8]
    rest = parts[:, order[8:]].sum(axis=1) if len(order) > 8 else None
    layers = [parts[:, i] for i in keep] + ([rest] if rest is not None else [])
    labels = [names[i] for i in keep] + (["other"] if rest is not None else [])
    fig, ax = plt.subplots(figsize=(9, 5))
    ax.stackplot(t, *layers, labels=labels)
    ax.plot(t, total, "k--", linewidth=0.8, label="total (all sources)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("horizontal position error variance (m$^2$)")
    ax.set_title("LinCov error budget")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    print("figure: " + png_path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
