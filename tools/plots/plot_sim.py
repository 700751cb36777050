#!/usr/bin/env python3
"""Plots of a `flexctl sim` run: reads DIR/trace.csv and DIR/summary.json, writes DIR/*.png.

Every scenario: tip position, tip force and the energy V of (15) over time. A scenario of several
runs (summary.json's "runs": stiffness-probe, damping-modes, faults): that plot per run in
DIR/runs/NAME/overview.png, and DIR/overview.png with one panel per run. human-interaction:
force against position in x and y with the commanded slope and the ideal impedance
Lambda x'' + D_x x' + K x = F driven by the same force (paper figs. 4-7). impact: z position and
z force over time (paper figs. 9, 10)."""
import json
import os
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def ideal_impedance(t, force, lam, damping, stiffness):
    """Translational part of the ideal impedance, integrated with the same force samples."""
    lam, damping, stiffness = (np.array(m)[:3, :3] for m in (lam, damping, stiffness))
    x = np.zeros(3)
    v = np.zeros(3)
    out = np.zeros((len(t), 3))
    lam_inv = np.linalg.inv(lam)
    for k in range(1, len(t)):
        h = t[k] - t[k - 1]
        a = lam_inv @ (force[k - 1] - damping @ v - stiffness @ x)
        v = v + h * a  # semi-implicit Euler at 1 kHz: far below the modes' periods
        x = x + h * v
        out[k] = x
    return out


def read_trace(path):
    """trace.csv as a dict of columns (np.loadtxt: several times faster than genfromtxt)."""
    with open(path) as fh:
        names = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {n: data[:, i] for i, n in enumerate(names)}


def plot_overview(trace, title, path):
    """Tip displacement, tip force and V over time."""
    t = trace["t_s"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for c in "xyz":
        axes[0].plot(t, (trace[c] - trace[c][0]) * 1000, label=c)
        axes[1].plot(t, trace["f" + c], label="f" + c)
    axes[0].set_ylabel("tip displacement (mm)")
    axes[1].set_ylabel("tip force (N)")
    axes[2].plot(t, trace["energy_J"])
    axes[2].set_ylabel("V of (15) (J)")
    axes[2].set_xlabel("t (s)")
    for a in axes[:2]:
        a.legend(fontsize=8)
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def run_verdict(run):
    """For a panel title: a fault entry's verdict, a mode's measured damping ratio ('' otherwise)."""
    figures = run.get("figures", {})
    if "measured_xi" in figures:
        return f" (measured xi {figures['measured_xi']:.2f})"
    passed = figures.get("passed", "none")
    return {True: " (passed)", False: " (FAILED)", None: " (report)"}.get(passed, "")


def plot_runs(out_dir, summary):
    """Each run's own overview, then one panel per run: |tip displacement| from its start."""
    runs = summary["runs"]
    traces = []
    for k, run in enumerate(runs, 1):
        print(f"plot_sim: {run['folder']} ({k}/{len(runs)})", file=sys.stderr, flush=True)
        trace = read_trace(os.path.join(out_dir, run["trace"]))
        plot_overview(trace, f"{summary['scenario']}: {run['name']}", os.path.join(out_dir, run["folder"], "overview.png"))
        traces.append(trace)
    columns = 4 if len(runs) > 9 else 3
    rows = (len(runs) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 2.2 * rows), squeeze=False)
    for ax, run, trace in zip(axes.flat, runs, traces):
        p = np.column_stack([trace[c] - trace[c][0] for c in "xyz"])
        ax.plot(trace["t_s"], np.linalg.norm(p, axis=1) * 1000, lw=0.8)
        ax.set_title(run["name"] + run_verdict(run), fontsize=8)
        ax.tick_params(labelsize=7)
    for ax in axes.flat[len(runs):]:
        ax.axis("off")
    for ax in axes[:, 0]:
        ax.set_ylabel("|tip moved| (mm)", fontsize=7)
    for ax in axes[-1, :]:
        ax.set_xlabel("t (s)", fontsize=7)
    fig.suptitle(f"{summary['scenario']}: {len(runs)} runs (each in runs/NAME/)")
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "overview.png"), dpi=100)
    plt.close(fig)


def main(out_dir):
    with open(os.path.join(out_dir, "summary.json")) as fh:
        summary = json.load(fh)
    name = summary.get("scenario", "")
    if "runs" in summary:
        plot_runs(out_dir, summary)
        return
    print(f"plot_sim: {out_dir}", file=sys.stderr, flush=True)
    trace = read_trace(os.path.join(out_dir, "trace.csv"))
    t = trace["t_s"]
    plot_overview(trace, name, os.path.join(out_dir, "overview.png"))

    if name == "human-interaction":
        force = np.column_stack([trace["fx"], trace["fy"], trace["fz"]])
        ideal = summary["ideal_impedance"]
        x_ideal = ideal_impedance(t, force, ideal["lambda"], ideal["damping"], ideal["stiffness"])
        for i, (c, key) in enumerate((("x", "commanded_x_N_per_m"), ("y", "commanded_y_N_per_m"))):
            fig, ax = plt.subplots(figsize=(6, 5))
            dx = (trace[c] - trace[c][0]) * 1000
            ax.plot(dx, trace["f" + c], label="simulated robot (link side)")
            ax.plot(x_ideal[:, i] * 1000, force[:, i], ":", label="ideal impedance, same force")
            span = np.array([dx.min(), dx.max()])
            ax.plot(span, summary[key] * span / 1000, "--", label=f"commanded {summary[key]:g} N/m")
            ax.set_xlabel(f"position {c} (mm)")
            ax.set_ylabel(f"force {c} (N)")
            ax.set_title(f"{c}: fitted slope {summary['slope_' + c + '_N_per_m']:.0f} N/m")
            ax.legend(fontsize=8)
            fig.tight_layout()
            fig.savefig(os.path.join(out_dir, f"force_position_{c}.png"), dpi=100)
            plt.close(fig)
    if name == "impact":
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        axes[0].plot(t, trace["z"] * 1000, label="tip z (link side)")
        desired = summary.get("desired_link_z_m")
        if desired:  # the set point's smoothstep, link side (fig. 9's dashed line)
            s = np.clip((t - t[0]) / desired["move_s"], 0.0, 1.0)
            z_d = desired["start"] + s * s * (3.0 - 2.0 * s) * (desired["end"] - desired["start"])
            axes[0].plot(t, z_d * 1000, "--", lw=1.0, label="desired (link side)")
        axes[0].axhline(summary["surface"]["z_m"] * 1000, color="gray", lw=0.8, label="surface")
        axes[0].set_ylabel("z (mm)")
        axes[0].legend(fontsize=8)
        axes[1].plot(t, trace["fz"])
        axes[1].set_ylabel("contact force z (N)")
        axes[1].set_xlabel("t (s)")
        axes[0].set_title(f"impact: peak {summary['peak_force_N']:.0f} N, steady {summary['steady_force_N']:.1f} N")
        fig.tight_layout()
        fig.savefig(os.path.join(out_dir, "impact_z.png"), dpi=100)
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
