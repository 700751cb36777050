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
import struct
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


key, other_key = os.path.join(a.work, "robot.key"), os.path.join(a.work, "other.key")
subprocess.run([a.flexctl, "image", "keygen", "--out", key], check=True)
subprocess.run([a.flexctl, "image", "keygen", "--out", other_key], check=True)


def start_robot(*extra):
    p = subprocess.Popen([a.flexctl, "virtual-robot", "--iface", a.iface, "--flash-dir", flash_dir, "--key", key, *extra],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    return p


def stop_robot(p):
    p.send_signal(signal.SIGTERM)
    out, err = p.communicate(timeout=60)
    c.check(p.returncode == 0, f"virtual-robot ends on SIGTERM with exit 0: {p.returncode} {err[-500:]}")


report = {}
robot = start_robot("--duration", "600")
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
    c.check(len(before) == 16 and "stiffness_Nm_per_rad" in before, f"params --get: every parameter of the set: {before}")
    # The supervision limits, as the node derived them from ROBOT.yaml (joint 3: 100 Nm rated, 2.23 rad/s x 1.5).
    c.check(before.get("joint_torque_limit_Nm") == 100.0 and abs(before.get("speed_limit_rad_per_s", 0) - 3.345) < 1e-6,
            f"params --get: the supervision limits the node wrote: {before}")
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
c.check(os.path.exists(flash3) and os.path.getsize(flash3) == 132 * 2048,
        "joint 3's flash file: 132 pages of 2 KiB (configuration, boot record, two slots)")
robot = start_robot("--duration", "600")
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

    # The firmware update. Images: a body, signed for these boards, unsigned, for another board,
    # with another robot's key, and cut short.
    body = os.path.join(a.work, "app.bin")
    with open(body, "wb") as fh:  # linked for a G474's slot 1 (the foreign image's sign needs a slot; a virtual board takes any)
        fh.write(struct.pack("<II", 0x20001000, 0x08040301) + os.urandom(24 * 1024 - 8))

    def sign(name, *args):
        out = os.path.join(a.work, name)
        subprocess.run([a.flexctl, "image", "sign", "--image", body, "--out", out, "--version", "0.9.1", "--build-id", "0x5eed",
                        *args], check=True, capture_output=True)
        return out
    good = sign("good.img", "--key", key, "--hardware", "virtual")
    foreign = sign("foreign.img", "--key", key, "--hardware", "stm32g474")
    wrong_key = sign("wrong-key.img", "--key", other_key, "--hardware", "virtual")
    cut = os.path.join(a.work, "cut.img")
    with open(good, "rb") as fh, open(cut, "wb") as out:
        out.write(fh.read()[:10000])
    unsigned = os.path.join(a.work, "unsigned.img")
    with open(good, "rb") as fh, open(unsigned, "wb") as out:
        data = bytearray(fh.read())
        data[32:64] = bytes(32)
        out.write(data)
    refusals = {}
    for name, img, message in [
            ("unsigned", unsigned, "refused, nothing was sent: the image is not signed"),
            ("another board", foreign, "refused, nothing was sent: joint 1 is a virtual board, the image is for stm32g474"),
            ("truncated", cut, "refused, nothing was sent: the image is truncated"),
            ("not an image", body, "not a joint-board image")]:
        r = flexctl("flash", "--iface", a.iface, "--image", img, "--all", *T)
        refusals[name] = r.stderr.strip()
        c.check(r.returncode == 1 and message in r.stderr, f"{name}: refused by name, exit 1: {r.stderr}")
    r = flexctl("flash", "--iface", a.iface, "--image", wrong_key, "--joint", "2", "--json", *T)
    res = json.loads(r.stdout) if r.stdout.startswith("{") else {}
    msg = res.get("boards", [{}])[0].get("message", "")
    refusals["another robot's key"] = msg
    c.check(r.returncode == 1 and "does not verify with this robot's key" in msg, f"another robot's key: refused by the board: {msg}")
    listed = flexctl("boards", "--iface", a.iface, "--json", *T)
    lj = json.loads(listed.stdout) if listed.returncode == 0 else {}
    c.check([b["joint"] for b in lj.get("in_bootloader", [])] == [2] and len(lj.get("boards", [])) == 6,
            f"the refusing board stays in its bootloader, the others run on: {lj.get('in_bootloader')}")
    report["refusals"] = refusals

    r = flexctl("flash", "--iface", a.iface, "--image", good, "--all", "--json", *T)
    c.check(r.returncode == 0, f"flash --all exits 0: {r.stderr[-800:]}")
    flashed = json.loads(r.stdout) if r.stdout.startswith("{") else {}
    report["flash"] = flashed
    fb = flashed.get("boards", [])
    c.check([b["joint"] for b in fb] == list(range(1, 8)) and all(b["ok"] for b in fb), f"all 7 updated: {fb}")
    c.check(all(b["after"]["firmware_version"] == "0.9.1" and b["after"]["build_id"] == "0x00005eed" for b in fb if b.get("after")),
            "each reports the image's version and build id")
    c.check(all(b["config_kept"] is True for b in fb if b["joint"] != 2), f"every configuration kept: {[b.get('config_kept') for b in fb]}")
    c.check(fb[1]["before"] is None if len(fb) > 1 else False, "joint 2 was flashed from its bootloader")
    table = flexctl("flash", "--iface", a.iface, "--image", good, "--joint", "5", *T)
    c.check(table.returncode == 0 and "all updated" in table.stdout and "0.9.1" in table.stdout, f"the table: {table.stdout}")
    listed = flexctl("boards", "--iface", a.iface, "--json", *T)
    versions = {b["joint"]: b["firmware_version"] for b in json.loads(listed.stdout)["boards"]} if listed.returncode == 0 else {}
    c.check(versions == {j: "0.9.1" for j in range(1, 8)}, f"flexctl boards shows the new version on all 7: {versions}")
    time.sleep(1.5)  # the new images confirm themselves after 1 s
finally:
    stop_robot(robot)

robot = start_robot("--duration", "600")
try:
    listed = flexctl("boards", "--iface", a.iface, "--json", *T)
    lj = json.loads(listed.stdout) if listed.returncode == 0 else {"boards": []}
    versions = {b["joint"]: b["firmware_version"] for b in lj["boards"]}
    c.check(versions == {j: "0.9.1" for j in range(1, 8)}, f"after a restart the boards still run 0.9.1: {versions}")
    crcs = {b["joint"]: b["config_crc"] for b in lj["boards"]}
    c.check(crcs.get(3) == crc, f"joint 3's saved set survived the update: {crcs.get(3)} vs {crc}")
finally:
    stop_robot(robot)

# The node on the updated boards: configured from ROBOT.yaml, enabled, the pose held.
robot = start_robot("--lockstep", "--duration", "2")
node = flexctl("node", "--iface", a.iface, "--lockstep", "--duration", "1.5", "--no-realtime")
out, err = robot.communicate(timeout=300)
nj = json.loads(node.stdout) if node.stdout.startswith("{") else {}
rj = json.loads(out) if out.startswith("{") else {}
report["session"] = {"node": nj, "robot_boards": rj.get("boards")}
c.check(node.returncode == 0 and nj.get("started") is True and nj.get("stopped") is False,
        f"the node starts and runs on the updated boards: {node.returncode} {node.stderr[-500:]}")
c.check(nj.get("max_tip_error_m", 1) < 1e-3, f"and holds the pose within 1 mm: {nj.get('max_tip_error_m')}")
c.check([b.get("firmware_version") for b in rj.get("boards", [])] == ["0.9.1"] * 7, f"the robot's boards run 0.9.1: {rj.get('boards')}")

with open(a.out, "w") as fh:
    json.dump({"passed": c.passed, "failures": c.failures, **report}, fh, indent=1)
c.finish()
