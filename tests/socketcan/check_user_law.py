#!/usr/bin/env python3
"""A user's own control law through the robot API on a real kernel CAN stack (inside the vcan
guest): examples/joint_hold (the library's SocketCAN backend: boards configured and confirmed,
enabled, the user's callback at 1 kHz, disabled at the end) against `flexctl virtual-robot
--lockstep` for 1 s of robot time. The run completes its 1000 cycles, the joints stay within a
degree of where they started, and every board ends disabled (ready) with nothing rejected.

    check_user_law.py --flexctl FLEXCTL --joint-hold JOINT_HOLD --iface IF --out RESULT.json"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--flexctl", required=True)
ap.add_argument("--joint-hold", required=True)
ap.add_argument("--iface", required=True)
ap.add_argument("--out", required=True)
a = ap.parse_args()
c = Checks()

robot = subprocess.Popen([a.flexctl, "virtual-robot", "--iface", a.iface, "--lockstep", "--duration", "3"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
time.sleep(0.5)
# A kernel in user space is not real time: a call may take milliseconds there (function, not timing).
law = subprocess.run([a.joint_hold, "--iface", a.iface, "--lockstep", "--duration", "1", "--budget", "0.1"],
                     capture_output=True, text=True, timeout=240)
robot_out, robot_err = robot.communicate(timeout=240)
print("joint_hold:", law.stdout.strip(), law.stderr.strip())
c.check(law.returncode == 0, f"joint_hold exits 0 (it exited {law.returncode}): {law.stderr.strip()}")
try:
    r = json.loads(law.stdout.strip().splitlines()[-1])
except (ValueError, IndexError):
    r = {}
c.check(r.get("started") is True and r.get("completed") is True, f"the user's law started and completed: {r}")
c.check(r.get("cycles") == 1000, f"1000 cycles of 1 ms: {r.get('cycles')}")
c.check(r.get("reason") == "", f"no stop reason: {r.get('reason')!r}")
c.check(0.0 <= r.get("strayed_rad", 1) < 0.02, f"the joints held within about a degree: {r.get('strayed_rad')} rad")
try:
    v = json.loads(robot_out.strip().splitlines()[-1])
except (ValueError, IndexError):
    v = {}
boards = v.get("boards", [])
c.check(len(boards) == 7, f"the virtual robot reports 7 boards: {len(boards)} ({robot_err.strip()[-300:]})")
c.check(all(b.get("state_name") == "ready" for b in boards), f"every board ended disabled: {[b.get('state_name') for b in boards]}")
c.check(all(b.get("frames_rejected") == 0 for b in boards), "no board rejected a frame")
c.check(v.get("enabled_cycles", 0) >= 1000, f"the boards ran enabled for the run: {v.get('enabled_cycles')}")
with open(a.out, "w") as f:
    json.dump({"joint_hold": r, "virtual_robot": {k: v.get(k) for k in ("cycles", "enabled_cycles", "ended_by", "max_tip_error_m")},
               "failures": c.failures}, f, indent=1)
c.finish()
