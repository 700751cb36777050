#!/usr/bin/env python3
"""Configs checked as a robot engineer would, on the command line (issue 19 items 6 to 8): every
message at the real line of the user's file, inside joints: too and under --set (where a value
from --set names the argument instead); joints counted from 1 with the YAML list index beside;
an equilibrium outside the URDF's joint limits and a bus load above 100 % refused before anything
runs or is written (sim, node, virtual-robot, design); a load above bus.load_limit a warning.
Usage: test_config_checks_cli.py FLEXCTL SOURCE_DIR"""
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

flexctl, source = sys.argv[1], sys.argv[2]
default_yaml = os.path.join(source, "config", "robots", "lwr7", "robot.yaml")
urdf = os.path.join(source, "config", "robots", "lwr7", "lwr7.urdf")
work = tempfile.mkdtemp(prefix="flex_config_checks_")
c = Checks()


def lines():
    return open(default_yaml).read().replace("urdf: lwr7.urdf", "urdf: " + urdf).split("\n")


def line_of(text_lines, start, nth=1):
    """1-based number of the nth line starting with `start`."""
    hits = [i + 1 for i, line in enumerate(text_lines) if line.startswith(start)]
    return hits[nth - 1]


def write(name, text_lines):
    path = os.path.join(work, name + ".yaml")
    with open(path, "w") as f:
        f.write("\n".join(text_lines))
    return path


def run(*args):
    return subprocess.run([flexctl, *args], capture_output=True, text=True, timeout=120)


def refused_everywhere(config, sets, message, what):
    """design, sim, node and virtual-robot refuse, naming `message`; sim writes nothing, node and
    virtual-robot stop before they open the (absent) CAN interface."""
    set_args = [a for s in sets for a in ("--set", s)]
    r = run("design", "--json", "--config", config, *set_args)
    c.check(r.returncode == 1 and message in r.stderr and r.stdout == "", f"design, {what}: rc {r.returncode}, {r.stderr!r}")
    out = os.path.join(work, "out_" + what.replace(" ", "_"))
    r = run("sim", "--scenario", "free-motion", "--no-plots", "--out", out, "--config", config, *set_args)
    c.check(r.returncode == 1 and message in r.stderr, f"sim, {what}: rc {r.returncode}, {r.stderr!r}")
    c.check(not os.path.exists(out), f"sim, {what}: wrote {out} although refused")
    for command in ("node", "virtual-robot"):
        r = run(command, "--iface", "flexnone0", "--no-realtime", "--duration", "0.01", "--config", config, *set_args)
        c.check(r.returncode == 1 and message in r.stderr and "flexnone0" not in r.stderr,
                f"{command}, {what}: rc {r.returncode}, {r.stderr!r}")


# --- The issue's example: a typo in joint 3's damping key, reported at its line (was line 1) ---
y = lines()
typo = line_of(y, "    damping_Nms_per_rad:", 3)
y[typo - 1] = "    dampng_Nms_per_rad: 8.0"
typo_yaml = write("typo", y)
r = run("design", "--config", typo_yaml)
c.check(r.returncode == 1 and f"{typo_yaml}:{typo}: joint 3 (joints[2]): unknown key 'dampng_Nms_per_rad'" in r.stderr,
        f"typo in joint 3 at line {typo}: {r.stderr!r}")
# Under --set the line is still the user's file's.
r = run("design", "--config", typo_yaml, "--set", "controller.torque_rate_limit_Nm_per_s=5", "--set", "joint1.gear_ratio=150")
c.check(r.returncode == 1 and f"{typo_yaml}:{typo}: joint 3 (joints[2]): unknown key 'dampng_Nms_per_rad'" in r.stderr,
        f"typo under --set at line {typo}: {r.stderr!r}")

# --- A value from --set names the argument ---
plain = write("plain", lines())
r = run("design", "--config", plain, "--set", "controller.torque_rate_limit_Nm_per_s=-1")
c.check(r.returncode == 1 and
        f"{plain}: --set controller.torque_rate_limit_Nm_per_s=-1: 'controller.torque_rate_limit_Nm_per_s' must be > 0" in r.stderr,
        f"--set value named: {r.stderr!r}")

# --- Joints by number from 1, or by list index; the dotted number refused with both forms ---
for key in ("joint3", "joints[2]"):
    r = run("design", "--json", "--config", plain, "--set", f"{key}.stiffness_Nm_per_rad=0")
    c.check(r.returncode == 1 and f"--set {key}.stiffness_Nm_per_rad=0: joint 3 (joints[2]): 'stiffness_Nm_per_rad'" in r.stderr,
            f"--set {key}: {r.stderr!r}")
r = run("design", "--json", "--config", plain, "--set", "joints.2.stiffness_Nm_per_rad=12000")
c.check(r.returncode == 1 and "write joint2 or joints[1] for joint 2, joint3 or joints[2] for joint 3" in r.stderr,
        f"joints.2 refused naming both forms: {r.stderr!r}")
r = run("design", "--help")
c.check(r.returncode == 0 and "joint3" in r.stdout and "joints[2]" in r.stdout and "counted from 1" in r.stdout,
        f"design --help documents the joint forms of --set: {r.stdout!r}")

# --- The equilibrium in degrees (the run): refused at its line, the joint named ---
y = lines()
eq = line_of(y, "  equilibrium_rad:")
y[eq - 1] = "  equilibrium_rad: [0, 34, 0, -80, 0, 63, 0]"
degrees_yaml = write("equilibrium_degrees", y)
refused_everywhere(degrees_yaml, [], f"{degrees_yaml}:{eq}: joint 2 (controller.equilibrium_rad[1]): the equilibrium 34 rad",
                   "equilibrium in degrees")
r = run("design", "--config", degrees_yaml)
c.check("outside the URDF's limits of lwr_joint_2, [-2.0944, 2.0944] rad" in r.stderr, f"the URDF's limits named: {r.stderr!r}")
refused_everywhere(plain, ["controller.equilibrium_rad[3]=-2.5"],
                   f"{plain}: --set controller.equilibrium_rad[3]=-2.5: joint 4 (controller.equilibrium_rad[3])", "equilibrium by set")

# --- The bus: above 100 % refused with the frame budget, above 60 % a warning ---
y = lines() + ["bus:", "  format: classic", ""]
classic_yaml = write("classic", y)
classic_line = len(y) - 1
refused_everywhere(classic_yaml, [], f"{classic_yaml}:{classic_line}: the CAN bus cannot carry the node cycle (load 222.0 %", "classic bus")
r = run("design", "--config", classic_yaml)
c.check("the cycle's frames need 2220.0 us of its 1000.0 us (1000 Hz)" in r.stderr and "state_a_1..7 7 x 135.0 us = 945.0 us" in r.stderr,
        f"the frame budget named: {r.stderr!r}")
# bus-budget still reports the overloaded config (it is the tool to see why).
r = run("bus-budget", "--config", classic_yaml)
c.check("load 222.0 %" in r.stdout, f"bus-budget reports the overloaded bus: {r.stdout!r} {r.stderr!r}")

busy_yaml = write("busy", lines() + ["bus:", "  data_bitrate_bps: 3000000", ""])
r = run("design", "--json", "--config", busy_yaml)
c.check(r.returncode == 0 and r.stdout.startswith("{"), f"a busy bus runs: rc {r.returncode} {r.stderr!r}")
c.check(": warning: the CAN bus load of the node cycle is 78.0 %, above bus.load_limit 60 %" in r.stderr, f"busy bus warning: {r.stderr!r}")
r = run("design", "--json", "--config", plain)
c.check(r.returncode == 0 and "warning" not in r.stderr, f"the default bus: no warning: {r.stderr!r}")

shutil.rmtree(work)
c.finish()
