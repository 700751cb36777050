#!/usr/bin/env python3
"""flexctl node and virtual-robot as a user runs them, where no CAN interface exists: a clear error
naming the interface, exit code 1, nothing on stdout; bad options refused. The run across a real
kernel CAN stack is the socketcan tier (tests/socketcan/vcan_robot.sh)."""
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

flexctl = sys.argv[1]
c = Checks()

for cmd in (["node", "--iface", "nosuchcan9", "--duration", "0.1"],
            ["virtual-robot", "--iface", "nosuchcan9", "--lockstep", "--duration", "0.1"]):
    r = subprocess.run([flexctl] + cmd, capture_output=True, text=True, timeout=30)
    c.check(r.returncode == 1, f"{cmd[0]}: exit code {r.returncode}")
    c.check("SocketCAN nosuchcan9" in r.stderr, f"{cmd[0]}: the error names the interface: {r.stderr!r}")
    c.check(r.stdout == "", f"{cmd[0]}: no summary when nothing ran: {r.stdout!r}")

for cmd, what in ((["node"], "--iface is required"),
                  (["node", "--iface", "vcan0", "--duration", "-1"], "a negative duration"),
                  (["node", "--iface", "vcan0", "--priority", "200"], "a priority beyond 99"),
                  (["virtual-robot", "--iface", "x" * 40], "an interface name too long")):
    r = subprocess.run([flexctl] + cmd, capture_output=True, text=True, timeout=30)
    c.check(r.returncode != 0 and r.stderr.strip() != "", f"{what} is refused: rc {r.returncode} {r.stderr!r}")

c.finish()
