#!/usr/bin/env python3
"""Board management on a real kernel CAN stack (run inside the vcan guest before the robot's
session): `flexctl virtual-robot` (wall clock) with its boards' flash in files; `flexctl boards`
lists all 7 with their identity (table and JSON); `flexctl params` reads a board's set, refuses a
set the rules forbid and an unknown key without sending anything, writes a set whose CRC it
confirms, and saves it; the robot is restarted on the same flash files and the board reports the
saved value and the same configuration CRC; a second `params` run is not refused as a replay.

    check_boards.py --flexctl FLEXCTL --iface IF --work DIR --out RESULT.json"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--flexctl", required=True)
ap.add_argument("--iface", required=True)
ap.add_argument("--work", required=True)
ap.add_argument("--out", required=True)
a = ap.parse_args()
c = Checks()
flash_dir = os.path.join(a.work, "board-flash")
# A guest kernel is not real time and the wall-clock robot may lag its 3 kHz: answers get a second.
T = ["--timeout", "1"]


def flexctl(*args):
    r = subprocess.run([a.flexctl, *args], capture_output=True, text=True, timeout=120)
    print(f"$ flexctl {' '.join(args)}\n{r.stdout}{r.stderr}", flush=True)
    return r


def start_robot():
    p = subprocess.Popen([a.flexctl, "virtual-robot", "--iface", a.iface, "--duration", "600", "--flash-dir", flash_dir],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    return p


def stop_robot(p):
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=60)
    c.check(p.returncode == 0, f"virtual-robot ends on SIGTERM with exit 0: {p.returncode} {err[-500:]}")


report = {}
robot = start_robot()
try:
    r = flexctl("boards", "--iface", a.iface, "--json", *T)
    c.check(r.returncode == 0, f"flexctl boards exits 0: {r.returncode}")
    listed = json.loads(r.stdout) if r.returncode == 0 else {"boards": []}
    boards = listed["boards"]
    report["boards"] = listed
    c.check([b["joint"] for b in boards] == list(range(1, 8)), f"every joint 1-7 listed: {[b['joint'] for b in boards]}")
    for b in boards:
        c.check(b["hardware"] == "virtual" and b["hardware_type"] == 3, f"joint {b['joint']}: hardware virtual: {b}")
        c.check(b["unique_id"].endswith(f"{b['joint']:08x}4c545256"), f"joint {b['joint']}: unique id VRTL and its joint: {b}")
        c.check(b["firmware_version"].count(".") == 2, f"joint {b['joint']}: a firmware version: {b}")
        c.check(b["config_crc"].startswith("0x") and len(b["config_crc"]) == 10, f"joint {b['joint']}: a configuration CRC: {b}")
    c.check(len({b["unique_id"] for b in boards}) == len(boards), "the unique ids differ")
    table = flexctl("boards", "--iface", a.iface, *T)
    c.check(table.returncode == 0 and table.stdout.splitlines()[0].startswith("joint") and len(table.stdout.splitlines()) == 8,
            f"the table: a header and 7 rows: {table.stdout}")

    got = flexctl("params", "--iface", a.iface, "--joint", "3", "--get", "--json", *T)
    c.check(got.returncode == 0, "params --get exits 0")
    before = json.loads(got.stdout)["params"] if got.returncode == 0 else {}
    c.check(len(before) == 8 and "stiffness_Nm_per_rad" in before, f"params --get: every torque-loop parameter: {before}")
    one = flexctl("params", "--iface", a.iface, "--joint", "3", "--get", "stiffness_Nm_per_rad", *T)
    c.check(one.returncode == 0 and one.stdout.startswith("stiffness_Nm_per_rad = "), f"params --get KEY: {one.stdout}")

    bad = flexctl("params", "--iface", a.iface, "--joint", "3", "--set", "stiffness_Nm_per_rad=-1", *T)
    c.check(bad.returncode == 1 and "refused, nothing was sent: joint stiffness K must be > 0 (stiffness_Nm_per_rad)" in bad.stderr,
            f"a set the rules refuse: exit 1, the rule and the key: {bad.stderr}")
    unknown = flexctl("params", "--iface", a.iface, "--joint", "3", "--set", "stiffnes=1", *T)
    c.check(unknown.returncode == 1 and "unknown parameter 'stiffnes'" in unknown.stderr, f"an unknown key: {unknown.stderr}")
    four = flexctl("params", "--iface", a.iface, "--joint", "4", "--get", "stiffness_Nm_per_rad", "--json", *T)
    four_before = json.loads(four.stdout)["params"]["stiffness_Nm_per_rad"] if four.returncode == 0 else None
    c.check(four_before is not None, "joint 4 answers too")

    s = flexctl("params", "--iface", a.iface, "--joint", "3", "--set", "stiffness_Nm_per_rad=9123.5", "--set",
                "damping_Nms_per_rad=21.25", "--save", "--json", *T)
    c.check(s.returncode == 0, f"params --set --save exits 0: {s.stderr}")
    written = json.loads(s.stdout) if s.returncode == 0 else {}
    report["set"] = written
    c.check(written.get("saved") is True, f"saved: {written}")
    c.check(written.get("set", {}).get("stiffness_Nm_per_rad", {}).get("now") == 9123.5, f"the new stiffness: {written}")
    again = flexctl("params", "--iface", a.iface, "--joint", "3", "--set", "damping_Nms_per_rad=21.25", "--json", *T)
    c.check(again.returncode == 0, "a second params run continues the board's stream (not refused as a replay)")
    crc = written.get("config_crc")
finally:
    stop_robot(robot)

flash3 = os.path.join(flash_dir, "joint-3.flash")
c.check(os.path.exists(flash3) and os.path.getsize(flash3) == 4096, "joint 3's flash file: two 2 KiB pages")
robot = start_robot()
try:
    after = flexctl("params", "--iface", a.iface, "--joint", "3", "--get", "--json", *T)
    values = json.loads(after.stdout)["params"] if after.returncode == 0 else {}
    report["after_restart"] = values
    c.check(values.get("stiffness_Nm_per_rad") == 9123.5 and values.get("damping_Nms_per_rad") == 21.25,
            f"after the restart, joint 3 runs what it saved: {values}")
    listed = flexctl("boards", "--iface", a.iface, "--json", *T)
    crcs = {b["joint"]: b["config_crc"] for b in json.loads(listed.stdout)["boards"]} if listed.returncode == 0 else {}
    c.check(crcs.get(3) == crc, f"and reports the configuration CRC it had when it saved: {crcs.get(3)} vs {crc}")
    others = flexctl("params", "--iface", a.iface, "--joint", "4", "--get", "stiffness_Nm_per_rad", "--json", *T)
    c.check(others.returncode == 0 and json.loads(others.stdout)["params"]["stiffness_Nm_per_rad"] == four_before,
            "joint 4 (nothing saved) starts with the config's")
finally:
    stop_robot(robot)

with open(a.out, "w") as fh:
    json.dump({"passed": c.passed, "failures": c.failures, **report}, fh, indent=1)
c.finish()
