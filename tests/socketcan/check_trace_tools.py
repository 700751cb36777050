#!/usr/bin/env python3
"""Trace interoperability on a real kernel CAN stack (run inside the vcan guest after the robot's
session): `flexctl record`'s log is read by python-can and equals candump's log of the same
session; a log python-can writes (classic, FD, 29-bit, remote, error frames) is read by `flexctl
decode`; canplayer and `flexctl replay --iface` each put the recorded log back onto the bus, and
what candump receives equals the file, frame for frame; canplayer replays the simulator's own log
(`flexctl sim`, interface sim0) at its speed: one second of log in 0.5 to 3 s of wall clock, not
the 1000 s of timestamps misread as microseconds, nor the 1 ms of microseconds misread as
nanoseconds (a guest kernel is not real time: the bounds are loose, the errors they catch are not)."""
import argparse
import json
import os
import signal
import subprocess
import sys
import time

import can
from can.io.canutils import CanutilsLogReader, CanutilsLogWriter

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402


def frames_of(path):
    """(id, is_fd, brs, data) of every data frame in a candump -L log, read by python-can."""
    with CanutilsLogReader(path) as reader:
        return [(m.arbitration_id, m.is_fd, m.bitrate_switch, bytes(m.data)) for m in reader
                if not m.is_error_frame and not m.is_remote_frame]


def capture(iface, out, action):
    """candump -L while action() runs; returns the captured log's frames."""
    dump = subprocess.Popen(["candump", "-L", "-r", "134217728", iface], stdout=open(out, "w"))
    time.sleep(0.3)
    action()
    last = -1
    for _ in range(60):  # until candump has caught up (its buffer is large)
        size = os.path.getsize(out)
        if size == last:
            break
        last = size
        time.sleep(0.5)
    dump.send_signal(signal.SIGINT)
    dump.wait()
    return frames_of(out)


def log_time(line):
    return float(line.split()[0].strip("()"))


def canplayer_sim_log(c, figures, a):
    """The first second of the simulator's log through canplayer onto the bus, timed."""
    lines = open(a.sim_log).read().splitlines()
    c.check(len(lines) > 1000, f"the simulator's log {a.sim_log} has {len(lines)} lines")
    if not lines:
        return
    start = log_time(lines[0])
    part = os.path.join(a.work, "sim_second.log")
    # Every 20th frame of the first second and its last: the log's own timestamps pace canplayer,
    # not the guest's speed at sending 8000 frames a second (a loaded User-Mode Linux took 4.4 s
    # for that alone, while the timing it checks was right).
    second = [ln for ln in lines if log_time(ln) - start <= 1.0]
    kept = second[::20] + ([second[-1]] if (len(second) - 1) % 20 else [])
    with open(part, "w") as f:
        f.write("\n".join(kept) + "\n")
    span_s = log_time(kept[-1]) - start
    c.check(0.99 <= span_s <= 1.0, f"the part replayed spans {span_s} s of log time")
    iface = next(ln.split()[1] for ln in kept)
    timing = {}

    def play():
        t0 = time.monotonic()
        try:
            subprocess.run(["canplayer", "-I", part, f"{a.iface}={iface}"], check=True, timeout=30)
        except subprocess.TimeoutExpired:
            timing["timeout"] = True
        timing["wall_s"] = time.monotonic() - t0

    got = capture(a.iface, os.path.join(a.work, "canplayer_sim_dump.log"), play)
    expected = frames_of(part)
    figures["canplayer_sim_log"] = {"frames": len(expected), "received": len(got), "log_span_s": span_s, **timing}
    c.check(not timing.get("timeout"), "canplayer ended within 30 s (a timestamp misread as microseconds takes 1000 s)")
    c.check(0.5 <= timing.get("wall_s", 0.0) <= 3.0,
            f"canplayer played {span_s:.6f} s of the simulator's log in {timing.get('wall_s', 0.0):.3f} s: expected 0.5 to 3 s")
    c.check(len(expected) > 300 and got == expected,
            f"canplayer of the simulator's log: candump received {len(got)} frames, the file has {len(expected)} (or they differ)")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--flexctl", required=True)
    ap.add_argument("--iface", required=True)
    ap.add_argument("--recorded", required=True, help="flexctl record's log of the session")
    ap.add_argument("--candump", required=True, help="candump -L's log of the same session")
    ap.add_argument("--work", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--sim-log", required=True, help="a CAN log flexctl sim wrote (interface sim0)")
    ap.add_argument("--replay-lines", type=int, default=8000, help="the first lines replayed onto the bus")
    a = ap.parse_args()
    c, figures = Checks(), {}
    expect = c.check

    recorded = frames_of(a.recorded)
    dumped = frames_of(a.candump)
    figures["recorded_frames"] = len(recorded)
    expect(len(recorded) > 1000, f"flexctl record wrote only {len(recorded)} frames")
    expect(recorded == dumped, f"flexctl record's log ({len(recorded)} frames) differs from candump's ({len(dumped)})")
    with open(a.recorded) as f:
        first = f.readline().split()[0]
    expect(len(first.split(".")[1]) >= 7, f"timestamps with at least 6 decimals: {first}")  # digits + ')'

    # python-can writes, flexctl decode reads.
    written = os.path.join(a.work, "python-can.log")
    with CanutilsLogWriter(written, channel="vcan0") as w:
        t = 1700000000.0
        msgs = [can.Message(timestamp=t, arbitration_id=0x3AB, data=b"\x01\x02", is_extended_id=False),  # no protocol frame
                can.Message(timestamp=t + 0.001, arbitration_id=0x020, data=bytes(range(20)), is_fd=True, bitrate_switch=True,
                            is_extended_id=False),
                can.Message(timestamp=t + 0.002, arbitration_id=0x1ABCDE0, data=b"\xff", is_extended_id=True),
                can.Message(timestamp=t + 0.003, arbitration_id=0x321, is_remote_frame=True, dlc=2, is_extended_id=False),
                can.Message(timestamp=t + 0.004, is_error_frame=True)]
        for m in msgs:
            w.on_message_received(m)
    p = subprocess.run([a.flexctl, "decode", written], capture_output=True, text=True)
    d = json.loads(p.stdout) if p.returncode == 0 else {}
    expect(p.returncode == 0 and d.get("frames") == len(msgs), f"flexctl decode of python-can's log: {p.stdout}{p.stderr}")
    expect(d.get("not_protocol") == 3 and d.get("unknown") == 1 and d.get("rejected") == 1,
           f"python-can's log decoded as 3 non-protocol, 1 unknown, 1 rejected (a bad command): {d}")

    # Back onto the bus: canplayer, then flexctl replay (twice the speed).
    part = os.path.join(a.work, "part.log")
    with open(a.recorded) as src, open(part, "w") as dst:
        for k, line in enumerate(src):
            if k >= a.replay_lines:
                break
            dst.write(line)
    expected = frames_of(part)
    got = capture(a.iface, os.path.join(a.work, "canplayer_dump.log"),
                  lambda: subprocess.run(["canplayer", "-I", part], check=True))
    figures["canplayer_frames"] = len(got)
    expect(got == expected, f"canplayer: candump received {len(got)} frames, the file has {len(expected)} (or they differ)")
    result = {}

    def flexctl_replay():
        r = subprocess.run([a.flexctl, "replay", part, "--iface", a.iface, "--speed", "2"], capture_output=True, text=True)
        result.update(json.loads(r.stdout) if r.returncode == 0 else {"error": r.stderr})

    got = capture(a.iface, os.path.join(a.work, "flexctl_replay_dump.log"), flexctl_replay)
    figures["flexctl_replay_frames"] = len(got)
    figures["flexctl_replay"] = result
    expect(got == expected, f"flexctl replay: candump received {len(got)} frames, the file has {len(expected)} (or they differ)")

    canplayer_sim_log(c, figures, a)

    out = {"passed": c.ok(), "failures": c.failures, **figures}
    with open(a.out, "w") as f:
        json.dump(out, f, indent=1)
    print(json.dumps(out))
    c.finish()


if __name__ == "__main__":
    sys.exit(main())
