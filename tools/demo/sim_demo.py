#!/usr/bin/env python3
"""The project's demo: the paper's two experiments (section V) in closed-loop simulation,
`flexctl sim --scenario human-interaction` and `--scenario impact`, with a markdown report of
their figures and plots."""
import argparse
import json
import os
import subprocess


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--flexctl", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    results = {}
    for scenario in ("human-interaction", "impact"):
        folder = os.path.join(args.out, scenario)
        # --force: a second demo replaces its own earlier results (flexctl sim refuses a non-empty folder).
        subprocess.run([args.flexctl, "sim", "--scenario", scenario, "--out", folder, "--force"], check=True,
                       stdout=subprocess.DEVNULL)
        with open(os.path.join(folder, "summary.json")) as fh:
            results[scenario] = json.load(fh)
    h, i = results["human-interaction"], results["impact"]
    report = os.path.join(args.out, "report.md")
    with open(report, "w") as fh:
        fh.write("# Closed-loop simulation of the paper's experiments\n\n")
        fh.write("Default robot lwr7, Cartesian impedance at 1 kHz on motor positions, the joint boards' fixed-point "
                 "torque loops at 3 kHz, one node cycle of transport delay.\n\n")
        fh.write("## V-A: human interaction (Table I, xi = 1, double diagonalization)\n\n")
        fh.write(f"| | fitted slope (N/m) | commanded (N/m) |\n|---|---|---|\n"
                 f"| x | {h['slope_x_N_per_m']:.0f} | {h['commanded_x_N_per_m']:.0f} |\n"
                 f"| y | {h['slope_y_N_per_m']:.0f} | {h['commanded_y_N_per_m']:.0f} |\n\n")
        for png in ("force_position_x.png", "force_position_y.png", "overview.png"):
            fh.write(f"![{png}](human-interaction/{png})\n\n")
        fh.write("## V-B: impact on a stiff surface (Table II, xi = 0.7)\n\n")
        fh.write("| figure | value |\n|---|---|\n")
        for key in ("peak_force_N", "steady_force_N", "expected_steady_force_N", "contact_lost_after_first_touch",
                    "cartesian_mass_z_kg", "cartesian_mass_z_without_torque_feedback_kg"):
            value = i[key]
            fh.write(f"| {key} | {value:.3f} |\n" if isinstance(value, float) else f"| {key} | {value} |\n")
        fh.write("\n![impact](impact/impact_z.png)\n\n![overview](impact/overview.png)\n")
    print(f"human-interaction: slope x {h['slope_x_N_per_m']:.0f} N/m (commanded 800), "
          f"slope y {h['slope_y_N_per_m']:.0f} N/m (commanded 5000)")
    print(f"impact: peak {i['peak_force_N']:.1f} N, steady {i['steady_force_N']:.2f} N "
          f"(expected {i['expected_steady_force_N']:.2f} N), contact lost after first touch: "
          f"{i['contact_lost_after_first_touch']}, Cartesian mass z {i['cartesian_mass_z_kg']:.2f} kg "
          f"({i['cartesian_mass_z_without_torque_feedback_kg']:.2f} kg without torque feedback)")
    print(f"report: {report}")


if __name__ == "__main__":
    main()
