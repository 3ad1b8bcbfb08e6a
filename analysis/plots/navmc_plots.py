#!/usr/bin/env python3
"""Figures of a navmc campaign (called by `navmc analyze`; usable on its own).

    navmc_plots.py CAMPAIGN.h5 SUMMARY.json OUT_DIR [--cell NAME] [--run R] [--from-s T0]

--run R also selects the row of truth_states / estimate_states (format 1.1) drawn as "estimated vs
true" for every cell; if the file holds fewer showcase runs, the first one is drawn. --from-s T0
draws only the analysis window t >= T0 (s since run start), the window `navmc analyze --from-s`
computed summary.json over.

Reads the HDF5 campaign (layout: montecarlo/SCHEMA.md) and the summary.json written by
`navmc analyze` (for bands and derived statistics). Writes PNGs into OUT_DIR and prints one line
"figure: NAME.png" per file. Per-run data are read one run (one hyperslab) at a time and the
innovations in blocks, so large campaigns do not need to fit in memory. Headless (Agg backend).
"""
import argparse
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FROM_S = None  # --from-s: start of the analysis window (s); None = the whole run
RAD2DEG = 180.0 / math.pi
UG = 9.80665e-6  # m/s^2 per micro-g
DPH = math.pi / 180.0 / 3600.0  # rad/s per deg/h

# Display scale divisor and unit of the blocks that are not plotted in their SI unit.
DISPLAY = {
    "attitude": (1.0 / RAD2DEG, "deg"),
    "accel_bias": (UG, "µg"),
    "gyro_bias": (DPH, "deg/h"),
    "accel_scale_factor": (1e-6, "ppm"),
    "gyro_scale_factor": (1e-6, "ppm"),
}


def _strings(values):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in values]


def state_groups(h5, g, n_states):
    """(block, state indices, display scale divisor, per-state units, component labels) of the
    cell's states, read from the file: the cell's own vocabulary (format >= 1.3), else the root's
    cut to the cell's n_states (montecarlo/SCHEMA.md). Nothing here knows a state index."""
    src = g if "state_names" in g.attrs else h5
    names = _strings(src.attrs["state_names"])
    units = _strings(src.attrs["state_units"])
    blocks = _strings(src.attrs["nees_blocks"])
    sizes = [int(d) for d in src.attrs["nees_block_dof"]]  # block NEES dof = block size
    groups, off = [], 0
    for block, size in zip(blocks, sizes):
        idx = list(range(off, off + size))
        off += size
        if idx[-1] >= n_states:
            break
        scale, unit = DISPLAY.get(block, (1.0, None))
        groups.append((block, idx, scale, [unit or units[j] for j in idx],
                       [names[j].rsplit("_", 1)[-1] for j in idx]))
    return groups


TITLES = {
    "position": "Position error (ECEF)",
    "velocity": "Velocity error (ECEF)",
    "attitude": "Attitude error ψ (ECEF)",
    "accel_bias": "Accelerometer bias estimation error (body)",
    "gyro_bias": "Gyro bias (drift) estimation error (body)",
    "clock": "Receiver clock error",
    "accel_scale_factor": "Accelerometer scale-factor estimation error (body)",
    "gyro_scale_factor": "Gyro scale-factor estimation error (body)",
}


def safe(name):
    return re.sub(r"[^A-Za-z0-9.\-]", "_", name)


def window(t):
    """Mask of the epochs of `t` (s) inside the analysis window (all without --from-s)."""
    t = np.asarray(t, dtype=float)
    return np.ones(t.shape, dtype=bool) if FROM_S is None else t >= FROM_S


def shade_outage(ax, cell):
    o = cell.get("outage_window_s")  # [start, end] (s)
    if o and o[0] is not None and o[1] is not None and o[1] > o[0]:
        start = o[0] if FROM_S is None else max(o[0], FROM_S)
        if o[1] > start:
            ax.axvspan(start, o[1], color="0.85", zorder=0, label="GPS outage")


def emit(out_dir, name, fig):
    fig.savefig(os.path.join(out_dir, name), dpi=110)
    plt.close(fig)
    print("figure: " + name)


def arr(x):
    return np.array([np.nan if v is None else v for v in x], dtype=float)


def gaps(t, *ys):
    """Insert NaN where consecutive samples are more than 1.5 median steps apart (no line
    across an outage)."""
    t = np.asarray(t, dtype=float)
    if t.size < 3:
        return (t,) + tuple(np.asarray(y, dtype=float) for y in ys)
    step = np.median(np.diff(t))
    cut = np.where(np.diff(t) > 1.5 * step)[0] + 1
    out_t = np.insert(t, cut, np.nan)
    return (out_t,) + tuple(np.insert(np.asarray(y, dtype=float), cut, np.nan) for y in ys)


def plot_anees(out_dir, cell):
    a = cell["anees"]
    t = arr(a["t_s"])
    if t.size == 0:
        return
    blocks = cell.get("block_nees", [])
    nis = cell.get("nis")
    rows = 2 + (1 if nis else 0)
    fig, axes = plt.subplots(rows, 1, figsize=(9, 3.0 * rows), sharex=True)
    ax = axes[0]
    shade_outage(ax, cell)
    ax.plot(t, arr(a["value"]), "b-", lw=1, label="ANEES")
    ax.plot(t, arr(a["lo"]), "r--", lw=0.8, label="Bonferroni χ² band")
    ax.plot(t, arr(a["hi"]), "r--", lw=0.8)
    ax.axhline(a["dof"], color="k", lw=0.5)
    ax.set_ylabel("ANEES (-)")
    ax.set_title(f"{cell['name']}: {a['name']} — {a['verdict']}")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[1]
    shade_outage(ax, cell)
    for b in blocks:
        ax.plot(arr(b["t_s"]), arr(b["value"]) / b["dof"], lw=0.9, label=b["name"].replace("NEES ", ""))
    if blocks:
        ax.plot(arr(blocks[0]["t_s"]), arr(blocks[0]["lo"]) / blocks[0]["dof"], "r--", lw=0.8,
                label="3-dof band")
        ax.plot(arr(blocks[0]["t_s"]), arr(blocks[0]["hi"]) / blocks[0]["dof"], "r--", lw=0.8)
    ax.set_ylabel("block ANEES / dof (-)")
    ax.legend(loc="upper right", fontsize=7, ncol=3)
    if nis:
        ax = axes[2]
        shade_outage(ax, cell)
        tn, vn, lo, hi = gaps(arr(nis["t_s"]), arr(nis["value"]), arr(nis["lo"]), arr(nis["hi"]))
        ax.plot(tn, vn, "g-", lw=1, label="pooled NIS / dof")
        ax.plot(tn, lo, "r--", lw=0.8, label="Bonferroni band (varies with dof)")
        ax.plot(tn, hi, "r--", lw=0.8)
        ax.set_ylabel("NIS / dof (-)")
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time since start (s)")
    fig.tight_layout()
    emit(out_dir, f"anees_{safe(cell['name'])}.png", fig)


def read_stats(g):
    s = g["stats"]
    return (g["time"][:], s["error_mean"][:], s["error_std"][:], s["variance_mean"][:])


def plot_envelopes(out_dir, g, cell, run):
    """Ensemble mean +- 3 std of the error and mean filter +- 3 sigma, with one run."""
    t, mean, std, var = read_stats(g)
    w = window(t)
    t, mean, std, var = t[w], mean[w], std[w], var[w]
    n_states = cell["n_states"]
    err = g["error"][run, :, :][w[: g["error"].shape[1]]] if "error" in g else None
    groups = state_groups(g.file, g, n_states)
    # [output] lincov: LinCov's true-error RMS per state (what an infinite ensemble would show).
    lc = g["lincov"] if "lincov" in g and "rms" in g["lincov"] else None
    fig, axes = plt.subplots(len(groups), 3, figsize=(13, 2.3 * len(groups)), sharex=True, squeeze=False)
    for r, (name, idx, scale, unit, labels) in enumerate(groups):
        for c in range(3):
            ax = axes[r][c]
            if c >= len(idx):
                ax.axis("off")
                continue
            j = idx[c]
            sc = scale
            shade_outage(ax, cell)
            m, s, f = mean[:, j] / sc, std[:, j] / sc, np.sqrt(var[:, j]) / sc
            ax.fill_between(t, m - 3 * s, m + 3 * s, color="tab:blue", alpha=0.25, label="ensemble mean ±3σ")
            ax.plot(t, 3 * f, "r--", lw=0.8, label="filter ±3σ (mean)")
            ax.plot(t, -3 * f, "r--", lw=0.8)
            if lc is not None and j < lc["rms"].shape[1]:  # LinCov may not model the optional blocks
                lt, lr = lc["time"][:], lc["rms"][:, j] / sc
                lt, lr = lt[window(lt)], lr[window(lt)]
                ax.plot(lt, 3 * lr, "g:", lw=1.0, label="LinCov ±3 RMS")
                ax.plot(lt, -3 * lr, "g:", lw=1.0)
            if err is not None:
                ax.plot(t[: err.shape[0]], err[:, j] / sc, "k-", lw=0.6, label=f"run {run}")
            u = unit[c]
            ax.set_ylabel(f"{name} {labels[c]} ({u})", fontsize=8)
            if r == 0 and c == 0:
                ax.legend(fontsize=7, loc="upper left")
    for c in range(3):
        axes[-1][c].set_xlabel("time since start (s)")
    fig.suptitle(f"{cell['name']}: errors with filter and ensemble ±3σ envelopes")
    fig.tight_layout()
    emit(out_dir, f"envelopes_{safe(cell['name'])}.png", fig)


def plot_run(out_dir, g, cell, run):
    """The paper's figures 8-1 .. 8-15: one run's estimate minus truth with the filter's +-3 sigma."""
    if "error" not in g:
        return
    t = g["time"][:]
    w = window(t)
    n = min(t.size, g["error"].shape[1])
    t, w = t[:n], w[:n]
    err = g["error"][run, :n, :][w]
    sig = g["sigma"][run, :n, :][w]
    t = t[w]
    n_states = cell["n_states"]
    for name, idx, scale, unit, labels in state_groups(g.file, g, n_states):
        fig, axes = plt.subplots(len(idx), 1, figsize=(8, 2.2 * len(idx)), sharex=True, squeeze=False)
        for c, j in enumerate(idx):
            ax = axes[c][0]
            sc = scale
            shade_outage(ax, cell)
            ax.plot(t, err[:, j] / sc, "b-", lw=0.8, label="estimate − truth")
            ax.plot(t, 3 * sig[:, j] / sc, "r--", lw=0.8, label="±3σ filter")
            ax.plot(t, -3 * sig[:, j] / sc, "r--", lw=0.8)
            u = unit[c]
            ax.set_ylabel(f"{labels[c]} ({u})")
            if c == 0:
                ax.legend(fontsize=7, loc="upper right")
        axes[-1][0].set_xlabel("time since start (s)")
        fig.suptitle(f"{TITLES.get(name, name)} — {cell['name']}, run {run}")
        fig.tight_layout()
        emit(out_dir, f"run{run}_{name}_{safe(cell['name'])}.png", fig)


# Groups of the truth_states / estimate_states components (format 1.1; attributes `components`,
# `component_units` of the datasets): (file tag, title, component indices).
NAV_GROUPS = [
    ("position", "Position", [0, 1, 2]),
    ("velocity", "Velocity (NED)", [3, 4, 5]),
    ("attitude", "Attitude (Euler z-y-x w.r.t. NED)", [6, 7, 8]),
    ("accel_bias", "Accelerometer biases (body)", [9, 10, 11]),
    ("gyro_bias", "Gyro drifts (body)", [12, 13, 14]),
    ("clock", "Receiver clock", [15, 16]),
]
WRAPPED = {6, 8}  # roll, yaw (deg): plotted continuously


def attr_strings(ds, name, n):
    v = ds.attrs.get(name)
    if v is None:
        return [""] * n
    return [x.decode() if isinstance(x, bytes) else str(x) for x in v]


def trajectory_run(g, run):
    """Row of truth_states to plot: `run` if stored, else the first (None if none)."""
    if "truth_states" not in g or "estimate_states" not in g:
        return None
    k = g["truth_states"].shape[0]
    if k == 0:
        return None
    return run if 0 <= run < k else 0


def plot_truth_vs_estimate(out_dir, g, cell, run):
    """The paper's figures 8-1 .. 8-15: estimated vs true navigation states of one run."""
    run = trajectory_run(g, run)
    if run is None:
        return
    t = g["time"][:]
    tru = g["truth_states"][run, :, :]
    est = g["estimate_states"][run, :, :]
    n = min(t.size, tru.shape[0])
    t, tru, est = t[:n], tru[:n], est[:n]
    w = window(t)
    t, tru, est = t[w], tru[w], est[w]
    if t.size == 0:
        return
    names = attr_strings(g["truth_states"], "components", tru.shape[1])
    units = attr_strings(g["truth_states"], "component_units", tru.shape[1])
    for tag, title, idx in NAV_GROUPS:
        if max(idx) >= tru.shape[1] or not np.isfinite(tru[:, idx]).any():
            continue
        have_est = np.isfinite(est[:, idx]).any()
        fig, axes = plt.subplots(len(idx), 1, figsize=(8, 2.3 * len(idx)), sharex=True, squeeze=False)
        for c, j in enumerate(idx):
            ax = axes[c][0]
            shade_outage(ax, cell)
            y_t = tru[:, j].astype(float)
            y_e = est[:, j].astype(float)
            if j in WRAPPED:
                # unwrap the truth, then keep the estimate within +-180 deg of it
                ok = np.isfinite(y_t)
                y_t[ok] = np.degrees(np.unwrap(np.radians(y_t[ok])))
                y_e = y_t + (y_e - y_t + 180.0) % 360.0 - 180.0
            ax.plot(t, y_t, "k-", lw=1.0, label="true")
            if have_est:
                ax.plot(t, y_e, "b--", lw=0.9, label="estimated")
            ax.set_ylabel(f"{names[j].replace('_', ' ')} ({units[j]})", fontsize=8)
            ax.ticklabel_format(axis="y", useOffset=False, style="plain") if tag != "position" else None
            if c == 0:
                ax.legend(fontsize=7, loc="best")
        axes[-1][0].set_xlabel("time since start (s)")
        fig.suptitle(f"{title}: estimated vs true — {cell['name']}, run {run}")
        fig.tight_layout()
        emit(out_dir, f"truth_vs_estimate_run{run}_{tag}_{safe(cell['name'])}.png", fig)


def innovation_ranges(g, n):
    """Row ranges of `innovations` to histogram: all rows, or with --from-s each run's rows of the
    epochs in the window (a run's rows are contiguous in epoch order, SCHEMA.md)."""
    if FROM_S is None or "innovation_offset" not in g:
        return [(0, n)]
    w = window(g["time"][:])
    ranges = []
    for r in range(g["innovation_offset"].shape[0]):
        off = g["innovation_offset"][r, :][w]
        cnt = g["innovation_count"][r, :][w]
        ok = (off >= 0) & (cnt > 0)
        if ok.any():
            ranges.append((int(off[ok].min()), int((off[ok] + cnt[ok]).max())))
    return ranges


def plot_innovations(out_dir, g, cell):
    if "innovations" not in g:
        return
    ds = g["innovations"]
    n = ds.shape[0]
    if n == 0:
        return
    edges = np.linspace(-5, 5, 101)
    counts = {0: np.zeros(100), 1: np.zeros(100), 2: np.zeros(100)}
    totals = {0: 0, 1: 0, 2: 0}
    block = 1 << 20
    for lo, hi in innovation_ranges(g, n):
        for s in range(lo, hi, block):
            rows = ds[s: min(s + block, hi)]
            acc = rows["accepted"] == 1
            for k in (0, 1, 2):
                z = rows["normalized"][acc & (rows["kind"] == k)].astype(float)
                totals[k] += z.size
                counts[k] += np.histogram(z, bins=edges)[0]
    kinds = [(k, t) for k, t in ((0, "pseudorange"), (1, "pseudorange rate"), (2, "position/velocity fix component"))
             if totals[k] > 0]
    if not kinds:
        return
    fig, axes = plt.subplots(1, len(kinds), figsize=(5.5 * len(kinds), 3.8), squeeze=False)
    axes = axes[0]
    x = np.linspace(-5, 5, 400)
    pdf = np.exp(-0.5 * x * x) / math.sqrt(2 * math.pi)
    width = edges[1] - edges[0]
    for (k, title), ax in zip(kinds, axes):
        ax.bar(edges[:-1], counts[k] / (totals[k] * width), width=width, align="edge", color="tab:blue",
               alpha=0.6, label=f"normalised innovations (n = {totals[k]})")
        ax.plot(x, pdf, "r-", lw=1.2, label="N(0, 1)")
        ax.set_xlabel("ν / √S (-)")
        ax.set_ylabel("density (-)")
        ax.set_title(f"{title} innovations")
        ax.legend(fontsize=7)
    fig.suptitle(cell["name"])
    fig.tight_layout()
    emit(out_dir, f"innovations_{safe(cell['name'])}.png", fig)


def plot_drift(out_dir, summary):
    series = [s for s in summary.get("drift", []) if any(p["outage_length_s"] > 0 for p in s["points"])]
    if not series:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for s in series:
        pts = [p for p in s["points"] if p["outage_length_s"] > 0]
        L = np.array([p["outage_length_s"] for p in pts])
        for ax, key in ((axes[0], "horizontal_m"), (axes[1], "vertical_m")):
            med = arr([p[key]["p50"] for p in pts])
            p95 = arr([p[key]["p95"] for p in pts])
            line, = ax.plot(L, med, "o-", label=f"{s['label']} median")
            ax.plot(L, p95, "s--", color=line.get_color(), label=f"{s['label']} 95 %")
    for ax, title in ((axes[0], "horizontal"), (axes[1], "vertical")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("outage length (s)")
        ax.set_ylabel(f"{title} error at end of outage (m)")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=6)
    fig.suptitle("Drift versus outage length")
    fig.tight_layout()
    emit(out_dir, "drift_vs_outage.png", fig)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("h5")
    p.add_argument("summary")
    p.add_argument("out_dir")
    p.add_argument("--cell", default="")
    p.add_argument("--run", type=int, default=0)
    p.add_argument("--from-s", type=float, default=None, help="analysis window t >= T0 (s since run start)")
    a = p.parse_args()
    global FROM_S
    FROM_S = a.from_s
    os.makedirs(a.out_dir, exist_ok=True)
    with open(a.summary) as f:
        summary = json.load(f)
    with h5py.File(a.h5, "r", swmr=True) as h5:
        for cell in summary["cells"]:
            g = h5[cell["group"]]
            plot_anees(a.out_dir, cell)
            plot_truth_vs_estimate(a.out_dir, g, cell, a.run)
            if cell.get("histories"):
                run = a.run if a.run < g["error"].shape[0] else 0
                plot_envelopes(a.out_dir, g, cell, run)
                plot_innovations(a.out_dir, g, cell)
                if cell["name"] == a.cell:
                    plot_run(a.out_dir, g, cell, run)
        plot_drift(a.out_dir, summary)
    return 0


if __name__ == "__main__":
    sys.exit(main())
