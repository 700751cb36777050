#!/usr/bin/env python3
"""The paper's human-interaction experiment (section V-A, figs. 6 and 7) from Python alone: the
simulated arm under the Cartesian impedance law while a hand pushes its tip in x and y; force
against link-side position per axis, with the commanded stiffness as a line.

    PYTHONPATH=build/host/python python3 examples/python/human_interaction.py --out force_position.png

Prints, as JSON, the slopes it fits (least squares with numpy) beside the simulator's own and the
commanded stiffness. Needs numpy and matplotlib (python3-numpy, python3-matplotlib)."""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flexjoint as fj  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="force_position.png", help="the figure (PNG)")
    parser.add_argument("--config", default="", help="ROBOT.yaml (default: the project's lwr7 with the paper's gains)")
    parser.add_argument("--transport", default="", choices=["", "can", "direct"], help="the simulated bus (default: can)")
    args = parser.parse_args()

    run = fj.run_scenario("human-interaction", config=args.config, transport=args.transport)
    trace, summary = run["trace"], run["summary"]
    figures = {}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, axis in zip(axes, "xy"):
        position, force = trace[axis], trace["f" + axis]
        slope = float(np.polyfit(position, force, 1)[0])
        commanded = summary[f"commanded_{axis}_N_per_m"]
        dx_mm = (position - position[0]) * 1e3
        ax.plot(dx_mm, force, label="simulated robot (link side)")
        span = np.array([dx_mm.min(), dx_mm.max()])
        ax.plot(span, commanded * span / 1e3, "--", label=f"commanded {commanded:g} N/m")
        ax.set_xlabel(f"position {axis} (mm)")
        ax.set_ylabel(f"force {axis} (N)")
        ax.set_title(f"{axis}: fitted slope {slope:.0f} N/m")
        ax.legend(fontsize=8)
        figures[axis] = {"slope_N_per_m": slope, "simulator_slope_N_per_m": summary[f"slope_{axis}_N_per_m"],
                         "commanded_N_per_m": commanded}
    fig.suptitle(f"human interaction, {summary['robot']['name']}: force against position (paper figs. 6, 7)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(json.dumps({"figure": args.out, "samples": len(trace["t_s"]), **figures}, indent=2))


if __name__ == "__main__":
    main()
