#!/usr/bin/env python3
"""The joint board's own safety under QEMU, on the test image (the product's runtime and fault
handlers): a stalled background ends in the watchdog's NMI, a processor fault in the HardFault
handler; each makes the outputs safe (no torque, brake on), leaves a record in no-init RAM and
resets, and the board boots latched in that fault and says so in its heartbeat. A receive ring
that overflows while the background is busy counts every frame it refused, and the heartbeat
carries the count. Prints the figures as JSON."""
import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

FAULT_CODES = {"watchdog": 10, "hard_fault": 11}  # protocol::FaultCode kWatchdogReset, kHardFault
FAULT_STATE = 4  # protocol::JointState::kFault
WATCHDOG_TICKS = 3  # the image's watchdog timeout (joint_board_test_main.cpp)


def run(image, mode):
    p = subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial", "none",
                        "-semihosting-config", "enable=on,target=native", "-icount", "shift=3", "-kernel", image,
                        "-append", mode], capture_output=True, text=True, timeout=120)
    lines = [l for l in (p.stdout + p.stderr).splitlines() if l.startswith("{")]
    return p.returncode, (json.loads(lines[-1]) if lines else {"raw": p.stdout + p.stderr})


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--image", required=True, help="joint-board-mps2-test.elf")
    a = ap.parse_args()
    c = Checks()
    if not c.check(os.path.exists(a.image), f"no test image at {a.image}: build the m4 preset (tools/run build)"):
        c.finish()
    report = {}
    for mode, cause in (("stall", "watchdog"), ("hardfault", "hard_fault")):
        rc, r = run(a.image, mode)
        report[mode] = r
        c.check(rc == 0 and r.get("cause") == cause, f"{mode}: rc {rc}, {r}")
        if r.get("cause") != cause:
            continue
        # The outputs were live (enabled: torque, brake off) when the handler took over and made them safe.
        c.check(r["brake_at_fault"] == 0 and r["motor_torque_raw_at_fault"] != 0, f"{mode}: the board was not running at the fault: {r}")
        c.check(r["motor_torque_raw_made_safe"] == 0 and r["brake_made_safe"] == 1, f"{mode}: the handler left the outputs live: {r}")
        late = r["fault_tick"] - r["failure_tick"]
        c.check(0 <= late <= WATCHDOG_TICKS, f"{mode}: the fault handler ran {late} ticks after the failure (at most {WATCHDOG_TICKS})")
        c.check(r["resets"] == 1, f"{mode}: reset count {r['resets']}")
        c.check(r["heartbeat_heard"] == 1 and r["heartbeat_fault"] == FAULT_CODES[cause] and r["heartbeat_state"] == FAULT_STATE,
                f"{mode}: after the reset the heartbeat does not report the latched fault: {r}")
        if mode == "hardfault":
            c.check(r["pc"] != 0, f"hardfault: no faulting address in the record: {r}")
    rc, r = run(a.image, "rx-overflow")
    report["rx-overflow"] = r
    c.check(rc == 0, f"rx-overflow: rc {rc}, {r}")
    if "ring_overflows" in r:
        c.check(r["ring_overflows"] == r["frames_sent"] - r["ring_capacity"], f"rx-overflow: refused {r['ring_overflows']} of {r['frames_sent']}")
        c.check(r["heartbeat_frames_dropped"] == r["ring_overflows"] == r["frames_dropped"] - r["frames_dropped_before"],
                f"rx-overflow: the heartbeat does not carry every refused frame: {r}")
    print(json.dumps(report))
    c.finish()


if __name__ == "__main__":
    sys.exit(main())
