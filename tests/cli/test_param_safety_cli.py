#!/usr/bin/env python3
"""Parameter safety on the command line: `--set KEY=VALUE` overrides of ROBOT.yaml on design, sim,
node and virtual-robot pass the file's own checks. Each violation (stiffness not positive
definite, K - K_e not positive definite by (27), condition (18), a limit, a non-finite value, an
unknown key) is an error that names it, and nothing is applied: sim writes no output folder, node
and virtual-robot stop before they open the CAN interface. A valid override is applied."""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

flexctl = sys.argv[1]
c = Checks()

violations = [
    ("controller.link_stiffness_N_per_m=[-800,5000,5000]", "values must be > 0"),
    ("controller.link_stiffness_N_per_m=[800,5e7,5000]", "K_ex^-1 - J K^-1 J^T"),
    ("joint1.torque_derivative_gain_Nms_per_rad=300", "condition (18)"),
    ("controller.torque_rate_limit_Nm_per_s=-5", "'controller.torque_rate_limit_Nm_per_s' must be > 0"),
    ("joint2.joint_torque_limit_Nm=0", "--set joint2.joint_torque_limit_Nm=0: joint 2 (joints[1]): 'joint_torque_limit_Nm' must be > 0"),
    ("joints[1].joint_torque_limit_Nm=0", "--set joints[1].joint_torque_limit_Nm=0: joint 2 (joints[1]): 'joint_torque_limit_Nm' must be > 0"),
    # The dotted number could count from 0 or from 1: refused, naming both accepted forms.
    ("joints.1.joint_torque_limit_Nm=100", "write joint1 or joints[0] for joint 1, joint2 or joints[1] for joint 2"),
    ("controller.damping_ratio=[1,1,.nan,1,1,1]", "is not a finite number"),
    ("controller.no_such_key=1", "the file has no key 'controller.no_such_key'"),
    ("controller.damping_ratio", "expected KEY=VALUE"),
]

for override, message in violations:
    r = subprocess.run([flexctl, "design", "--json", "--set", override], capture_output=True, text=True)
    c.check(r.returncode == 1 and message in r.stderr and r.stdout == "", f"design --set {override}: rc {r.returncode}, {r.stderr!r}")

    out = os.path.join(tempfile.mkdtemp(), "run")
    r = subprocess.run([flexctl, "sim", "--scenario", "free-motion", "--no-plots", "--out", out, "--set", override],
                       capture_output=True, text=True)
    c.check(r.returncode == 1 and message in r.stderr, f"sim --set {override}: rc {r.returncode}, {r.stderr!r}")
    c.check(not os.path.exists(out), f"sim --set {override}: wrote {out} although refused")

    for command in ("node", "virtual-robot"):
        # An interface that does not exist: the parameters must be refused before it is opened.
        r = subprocess.run([flexctl, command, "--iface", "flexnone0", "--no-realtime", "--duration", "0.01", "--set", override],
                           capture_output=True, text=True, timeout=60)
        c.check(r.returncode == 1 and message in r.stderr and "flexnone0" not in r.stderr,
              f"{command} --set {override}: rc {r.returncode}, {r.stderr!r}")

# A valid override applies: design reports the damping ratio asked for, on every axis.
r = subprocess.run([flexctl, "design", "--json", "--set", "controller.damping_ratio=[0.7,0.7,0.7,0.7,0.7,0.7]",
                    "--set", "controller.link_stiffness_N_per_m=[1000,5000,5000]"], capture_output=True, text=True)
c.check(r.returncode == 0, "design with valid overrides: " + r.stderr)
if r.returncode == 0:
    report = json.loads(r.stdout)
    c.check(report.get("damping_ratio_commanded") == [0.7] * 6,
          f"design: damping_ratio_commanded is {report.get('damping_ratio_commanded')}")
    requested = report.get("requested_link_stiffness")
    c.check(requested is not None and abs(requested[0][0] - 1000.0) < 1e-9,
          f"design: requested link stiffness x is {requested and requested[0][0]}, not 1000")

c.finish()
