#!/usr/bin/env python3
"""Checks a vcan run of `flexctl node` against `flexctl virtual-robot --lockstep`.

The candump -L trace: between two consecutive commands (0x020, CAN FD) every joint's state
(0x101 ... 0x107) appears exactly once, in every cycle of the session; the JSON summaries: no
frame rejected, no state missing, the node never stopped, the pose held within the tolerance, at
least DURATION seconds of robot time.
"""
import argparse
import json
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

LINE = re.compile(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3,8})(##?)([0-9A-Fa-f]*)$")
COMMAND_ID, STATE_BASE, JOINTS = 0x020, 0x100, 7


def read_trace(path):
    frames = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            m = LINE.match(line)
            if not m:
                raise SystemExit(f"{path}:{n}: not a candump -L line: {line!r}")
            frames.append((float(m.group(1)), int(m.group(3), 16), m.group(4) == "##"))
    return frames


# The value tables of state_1's state and fault in the committed DBC.
DBC_TEXT = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "common", "protocol", "flexjoint.dbc")).read()
DBC_NAMES = {sig: {int(v): n for v, n in re.findall(r'(\d+) "([^"]*)"', m.group(1))}
             for sig in ("state", "fault") for m in [re.search(r"^VAL_ 257 " + sig + r" (.*) ;$", DBC_TEXT, re.M)] if m}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--trace", required=True)
    ap.add_argument("--node", required=True)
    ap.add_argument("--robot", required=True)
    ap.add_argument("--duration", type=float, required=True)
    ap.add_argument("--tolerance-m", type=float, default=1e-3)
    ap.add_argument("--out", required=True)
    ap.add_argument("--flexctl", help="also replay the trace into the node's and every board's code (bit-exact)")
    ap.add_argument("--scope", help="flexctl scope's summary line (its frames are on the bus too)")
    ap.add_argument("--scope-capture", help="the capture: recomputed by flexctl replay-scope, bit for bit")
    ap.add_argument("--config", help="ROBOT.yaml (default: the project's lwr7), for the scope's JOINT.yaml")
    a = ap.parse_args()

    c = Checks()
    expect = c.check

    node = json.loads(open(a.node).read().strip().splitlines()[-1])
    robot = json.loads(open(a.robot).read().strip().splitlines()[-1])
    # The reload with a broken config (vcan_robot.sh): refused by name, nothing taken over.
    node_err = open(os.path.join(os.path.dirname(a.node), "node.err")).read()
    reloads = node.get("reloads", {})
    expect(reloads.get("refused") == 1 and reloads.get("applied") == 0 and reloads.get("taken_by_the_loop") == 0,
           f"the broken reload: {reloads} (expected 1 refused, none applied or taken)")
    expect("refused, the running parameters stay" in node_err and "'controller.torque_rate_limit_Nm_per_s' must be > 0" in node_err,
           "node.err does not name the refused reload's violation: " + node_err[-400:])
    frames = read_trace(a.trace)

    # Cycles: the intervals between consecutive command frames, from the first command after
    # which every joint reports, to the last one.
    commands = [i for i, f in enumerate(frames) if f[1] == COMMAND_ID]
    intervals = list(zip(commands, commands[1:]))
    states_per_interval = []
    for lo, hi in intervals:
        ids = [frames[i][1] for i in range(lo + 1, hi)]
        states_per_interval.append(sorted(i - STATE_BASE for i in ids if STATE_BASE < i <= STATE_BASE + JOINTS))
    full = list(range(1, JOINTS + 1))
    first = next((k for k, s in enumerate(states_per_interval) if s == full), None)
    expect(first is not None, "no cycle with the states of every joint")
    irregular = []
    if first is not None:
        # The last interval holds the session end (disable); the one after the robot's last cycle
        # may be cut short.
        for k in range(first, len(states_per_interval) - 1):
            if states_per_interval[k] != full:
                irregular.append(k)
    expect(not irregular, f"{len(irregular)} cycles without exactly one state per joint (first: {irregular[:5]})")
    expect(all(f[2] for f in frames if f[1] == COMMAND_ID or STATE_BASE < f[1] <= STATE_BASE + JOINTS),
           "a command or state frame that is not CAN FD")
    scope = {}
    if a.scope:
        text = open(a.scope).read().strip()
        scope = json.loads(text.splitlines()[-1]) if text else {}
        expect(bool(scope), "flexctl scope wrote no summary (see scope.err)")
    sent = node.get("frames_sent", 0) + robot.get("frames_sent", 0) + scope.get("frames_sent", 0)
    expect(len(frames) == sent, f"the trace holds {len(frames)} frames, node and robot sent {sent}")
    expect(len(commands) == robot.get("commands_received"),
           f"the trace holds {len(commands)} commands, the robot received {robot.get('commands_received')}")
    checked_cycles = 0 if first is None else len(states_per_interval) - 1 - first
    expect(checked_cycles > 0, f"no cycle of the trace was checked ({len(frames)} frames, {len(commands)} commands)")

    expect(node.get("started") is True, "the node never started the robot")
    expect(node.get("stopped") is False, f"the node stopped the robot (joint {node.get('stopped_for_joint')})")
    expect(node.get("frames_rejected") == 0, f"node rejected {node.get('frames_rejected')} frames")
    expect(node.get("states_missing") == 0, f"node missed {node.get('states_missing')} states")
    expect(robot.get("frames_rejected") == 0, f"boards rejected {robot.get('frames_rejected')} frames")
    expect(robot.get("irregular_cycles") == 0, f"{robot.get('irregular_cycles')} robot cycles without one whole command")
    expect(robot.get("robot_time_s", 0) >= a.duration - 1e-9, f"robot time {robot.get('robot_time_s')} s < {a.duration} s")
    expect(robot.get("max_tip_error_m", 1) <= a.tolerance_m, f"tip moved {robot.get('max_tip_error_m')} m > {a.tolerance_m} m")
    expect(node.get("max_tip_error_m", 1) <= a.tolerance_m, f"node's tip error {node.get('max_tip_error_m')} m > {a.tolerance_m} m")
    # Every joint's board reports, once, and none ended in fault (state 4) or with a fault code.
    boards = robot.get("boards")
    expect(isinstance(boards, list) and sorted(b.get("joint") for b in boards) == list(range(1, JOINTS + 1)),
           f"the robot's summary lists the boards of joints 1 to {JOINTS}: {boards}")
    for b in boards if isinstance(boards, list) else []:
        expect(isinstance(b.get("state"), int) and isinstance(b.get("fault"), int) and b["state"] != 4 and b["fault"] == 0,
               f"board {b.get('joint')} ended in state {b.get('state')}, fault {b.get('fault')}")
        expect(b.get("frames_rejected") == 0, f"board {b.get('joint')} rejected {b.get('frames_rejected')} frames")
        # The names beside the numbers are the DBC's (one table: flex/protocol/value_names.hpp).
        expect(b.get("state_name") == DBC_NAMES["state"].get(b.get("state")) and
               b.get("fault_name") == DBC_NAMES["fault"].get(b.get("fault")),
               f"board {b.get('joint')}: state {b.get('state')} named {b.get('state_name')!r}, fault {b.get('fault')} "
               f"named {b.get('fault_name')!r}; the DBC's: {DBC_NAMES}")

    replays = {}
    if a.flexctl:
        import subprocess
        for into in (["node"], *[["joint", str(j)] for j in range(1, JOINTS + 1)]):
            p = subprocess.run([a.flexctl, "replay", a.trace, "--into", *into], capture_output=True, text=True)
            r = json.loads(p.stdout) if p.stdout.strip() else {"error": p.stderr}
            replays[" ".join(into)] = {k: r.get(k) for k in ("bit_exact", "cycles", "steps", "frames_compared", "first_mismatch")}
            expect(p.returncode == 0 and r.get("bit_exact") is True, f"replay --into {' '.join(into)}: {r}")

    scope_replay = {}
    if a.scope_capture and a.flexctl and scope:
        import subprocess
        import tempfile
        import yaml
        here = os.path.dirname(os.path.abspath(__file__))
        config = a.config or os.path.join(here, "..", "..", "config", "robots", "lwr7", "robot.yaml")
        cfg = yaml.safe_load(open(config))
        j = cfg["joints"][scope["joint"] - 1]
        keys = ("motor_inertia_kgm2", "desired_motor_inertia_kgm2", "stiffness_Nm_per_rad", "damping_Nms_per_rad",
                "torque_derivative_gain_Nms_per_rad", "tau_dot_cutoff_hz", "motor_torque_limit_Nm")
        joint_yaml = os.path.join(tempfile.mkdtemp(), "joint.yaml")
        with open(joint_yaml, "w") as f:
            f.write("joint:\n  rate_hz: %r\n" % cfg["robot"]["joint_rate_hz"] + "".join("  %s: %r\n" % (k, j[k]) for k in keys))
        p = subprocess.run([a.flexctl, "replay-scope", a.scope_capture, "--params", joint_yaml], capture_output=True, text=True)
        scope_replay = json.loads(p.stdout) if p.stdout.strip() else {"error": p.stderr}
        expect(p.returncode == 0 and scope_replay.get("bit_exact") is True and scope_replay.get("ticks") == 256,
               f"replay-scope of the capture: {scope_replay}")

    result = {
        "passed": c.ok(),
        "scope": scope,
        "scope_replay": scope_replay,
        "replays": replays,
        "failures": c.failures,
        "trace_frames": len(frames),
        "trace_commands": len(commands),
        "checked_cycles": checked_cycles,
        "robot_time_s": robot.get("robot_time_s"),
        "robot_max_tip_error_m": robot.get("max_tip_error_m"),
        "node_max_tip_error_m": node.get("max_tip_error_m"),
        "node_frames_rejected": node.get("frames_rejected"),
        "boards_frames_rejected": robot.get("frames_rejected"),
        "node_cycles": node.get("cycles"),
        "node_deadline_misses": node.get("deadline_misses"),
    }
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)
    print(json.dumps(result))
    c.finish()


if __name__ == "__main__":
    sys.exit(main())
