#!/usr/bin/env python3
"""Prints the README's simulation figures from one run of every scenario (default robot, over the
simulated CAN bus), so that the README can be refreshed from them and its tables agree:
the bus-failure table ("Over the simulated CAN bus"), the paper scenarios over the bus, the
damping table ("Damping on the real loop") and the fault-injection table.

Usage: tools/readme_figures.py [--flexctl build/host/tools/flexctl] [--config ROBOT.yaml]"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def sim(flexctl, scenario, out, config):
    cmd = [flexctl, "sim", "--scenario", scenario, "--out", os.path.join(out, scenario), "--no-plots"]
    if config:
        cmd += ["--config", config]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"readme_figures: {' '.join(cmd)} failed:\n{r.stderr}")
    return json.load(open(os.path.join(out, scenario, "summary.json")))


def um(m):
    return f"{m * 1e6:.0f} um"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--flexctl", default=os.path.join(here, "..", "build", "host", "tools", "flexctl"))
    p.add_argument("--config", default="")
    a = p.parse_args()
    out = tempfile.mkdtemp(prefix="readme_figures_")
    s = {name: sim(a.flexctl, name, out, a.config) for name in
         ("node-silent", "joint-silent", "stiffness-probe", "free-motion", "human-interaction", "impact",
          "damping-modes", "faults")}

    ns, js = s["node-silent"], s["joint-silent"]
    print("### Over the simulated CAN bus: a tier fails\n")
    print("| scenario | figure | value |\n|---|---|---|")
    print(f"| node-silent | largest tip displacement after the node goes silent | {um(ns['max_tip_displacement_m'])} (goal 20 mm) |")
    print(f"| node-silent | time until at rest (tip speed below 1 mm/s) | {ns['time_to_rest_s']:.3f} s (goal 0.5 s) |")
    faults = sorted({b["fault_name"] for b in ns["boards_at_end"]})
    print(f"| node-silent | tip displacement once commands resume (no reset) | {um(ns['tip_displacement_after_resume_m'])}: "
          f"every board stays in fault ({', '.join(faults)}) |")
    print(f"| joint-silent | cycles from the failure to the node's stop | {js['detection_cycles']} (goal 3) |\n")

    sp, fm, hi, im = s["stiffness-probe"], s["free-motion"], s["human-interaction"], s["impact"]
    worst = max(abs(e) for e in sp["diagonal_relative_error"])
    print("### The paper's scenarios over the bus\n")
    print(f"stiffness-probe within {100 * worst:.2f} % of the commanded diagonal; free-motion: V rose by at most "
          f"{fm['max_energy_increase_J']:.3g} J; human-interaction {hi['slope_x_N_per_m']:.1f} and "
          f"{hi['slope_y_N_per_m']:.0f} N/m (commanded {hi['commanded_x_N_per_m']:.0f} and "
          f"{hi['commanded_y_N_per_m']:.0f}); impact steady {im['steady_force_N']:.2f} N vs "
          f"K_z times the error {im['expected_steady_force_N']:.2f} N, peak {im['peak_force_N']:.0f} N\n")

    print("### Damping on the real loop (damping-modes)\n")
    print("| robot | xi = 0.7: measured | xi = 1.0: measured | fitted omega / design |\n|---|---|---|---|")
    modes = s["damping-modes"]["modes"]
    cols = []
    for xi in (0.7, 1.0):
        m = [x["measured_xi"] for x in modes if x["commanded_xi"] == xi]
        cols.append(f"{min(m):.3f}-{max(m):.3f}")
    ratio = [x["measured_natural_frequency_rad_per_s"] / x["natural_frequency_rad_per_s"] for x in modes]
    name = s["damping-modes"]["robot"]["name"]
    print(f"| {name} | {cols[0]} | {cols[1]} | {min(ratio):.2f}-{max(ratio):.2f} |\n")
    print("| mode | xi commanded | measured | omega design (rad/s) | fitted |\n|---|---|---|---|---|")
    for x in modes:
        print(f"| {x['mode']} | {x['commanded_xi']} | {x['measured_xi']:.3f} | {x['natural_frequency_rad_per_s']:.1f} | "
              f"{x['measured_natural_frequency_rad_per_s']:.1f} |")
    print()

    print("### Fault injection (faults)\n")
    print("| name | expected | measured | passed |\n|---|---|---|---|")
    for e in s["faults"]["scenarios"]:
        passed = {True: "yes", False: "NO", None: "report (null)"}[e["passed"]]
        print(f"| {e['name']} | {e['expected']} | {e['measured']} | {passed} |")
    print(f"\nall_passed: {s['faults']['all_passed']}, stable_up_to_delay_cycles: "
          f"{s['faults']['stable_up_to_delay_cycles']}")


if __name__ == "__main__":
    main()
