#!/usr/bin/env python3
"""Figures for `navmc characterize`: python3 characterize_plots.py REPORT_DIR

Reads allan.csv, acf.csv and summary.json written by navmc into REPORT_DIR and writes
allan_gyro.png, allan_accel.png (overlapping Allan deviation per axis, 1-sigma intervals from
the cluster count, fitted terms) and acf_gyro.png, acf_accel.png (autocorrelation of the
low-pass part with the fitted exponential). Needs numpy and matplotlib (Debian:
python3-numpy, python3-matplotlib). Exit status 1 with a message if they are missing.
"""
import csv
import json
import math
import os
import sys

try:
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:  # the C++ side reports this in the report too
    print(f"characterize_plots.py: {e}; install python3-numpy and python3-matplotlib", file=sys.stderr)
    sys.exit(1)

DEG_PER_H = math.pi / 180.0 / 3600.0  # rad/s per deg/h
MICRO_G = 9.80665e-6                   # m/s^2 per ug


def read_csv(path):
    rows = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rows.setdefault(r["channel"], []).append(r)
    return rows


def col(rows, key):
    return np.array([float(r[key]) for r in rows])


def main(d):
    allan = read_csv(os.path.join(d, "allan.csv"))
    acf = read_csv(os.path.join(d, "acf.csv"))
    with open(os.path.join(d, "summary.json")) as f:
        summary = json.load(f)
    info = {c["name"]: c for c in summary["channels"]}
    for sensor, scale, unit in (("gyro", DEG_PER_H, "deg/h"), ("accel", MICRO_G, "ug")):
        names = [f"{sensor}_{a}" for a in "xyz"]
        fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), sharey=True)
        for ax, n in zip(axes, names):
            rows = allan.get(n, [])
            if not rows:
                continue
            tau = col(rows, "tau_s")
            adev = col(rows, "adev") / scale
            lo = col(rows, "adev_low") / scale
            hi = col(rows, "adev_high") / scale
            ax.fill_between(tau, lo, hi, color="C0", alpha=0.25, label="1-sigma (clusters)")
            ax.loglog(tau, adev, "o-", color="C0", ms=3, label="overlapping ADEV")
            ax.loglog(tau, col(rows, "fit") / scale, "k-", lw=1.5, label="term fit")
            for key, style, lab in (("fit_quantization", "C1--", "quantization (-1)"),
                                    ("fit_white", "C2--", "white (-1/2)"),
                                    ("fit_gm", "C3--", "Gauss-Markov"),
                                    ("fit_rrw", "C4--", "rate random walk (+1/2)")):
                v = col(rows, key) / scale
                if np.any(v > 0):
                    ax.loglog(tau, np.where(v > 0, v, np.nan), style, lw=1, label=lab)
            c = info[n]
            txt = [f"N = {c['white'] / scale:.3g} {unit}/sqrt(Hz)"]
            if c["bias_instability"] is not None:
                txt.append(f"B = {c['bias_instability'] / scale:.3g} {unit} @ {c['floor_tau_s']:.3g} s")
            if c["gm_detected"]:
                txt.append(f"GM: sigma {c['gm_sigma'] / scale:.3g} {unit}, tau {c['gm_tau_s']:.3g} s")
            ax.text(0.03, 0.03, "\n".join(txt), transform=ax.transAxes, fontsize=8, va="bottom")
            ax.set_title(n)
            ax.set_xlabel("tau (s)")
            ax.grid(True, which="both", alpha=0.3)
        axes[0].set_ylabel(f"Allan deviation ({unit})")
        axes[0].legend(fontsize=7, loc="upper right")
        fig.tight_layout()
        fig.savefig(os.path.join(d, f"allan_{sensor}.png"), dpi=110)
        plt.close(fig)

        fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
        for ax, n in zip(axes, names):
            rows = acf.get(n, [])
            if not rows:
                continue
            lag = col(rows, "lag_s")
            a = col(rows, "acf") / scale ** 2
            m = col(rows, "model") / scale ** 2
            ax.plot(lag[1:], a[1:], ".", ms=3, label="ACF of low-pass part (lag >= 1 bin)")
            if np.any(m != 0):
                ax.plot(lag[1:], m[1:], "r-", label="fitted exponential")
            c = info[n]
            ax.set_title(f"{n}: bin {c['acf_bin_s']:.3g} s, fit lags 1..{c['acf_fit_lags']}")
            ax.axhline(0, color="k", lw=0.5)
            if c["gm_detected"]:
                ax.axvline(c["gm_tau_s"], color="r", lw=0.5, ls=":")
            ax.set_xlabel("lag (s)")
            ax.set_ylabel(f"autocorrelation ({unit}^2)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(d, f"acf_{sensor}.png"), dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1])
