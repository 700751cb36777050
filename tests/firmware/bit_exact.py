#!/usr/bin/env python3
"""The joint-board image under QEMU (mps2-an386, semihosting) against the host build of the same
source, bit for bit: joint_vector records a board's inputs from the simulated robot over CAN,
the host build and the image each run them, and every output (motor torque, brake, state and
fault per tick; every frame the board sent) must be equal. A mismatch names the first tick and
field that differ. Each joint of the robot is a separate vector (different parameters).

Besides the 7 recorded vectors, two scripted ones (joint_vector synth, CAN FD and classic) drive
what the recorded run never reaches: the clamps and the rate limit, every sensor fault, a version
mismatch, a parameter set applied, aborted and refused, a scope capture and its upload.

The image runs its three contexts (hal/mps2_an386/runtime.hpp) under QEMU -icount shift=2: the control
interrupt from a CMSDK timer, each frame delivered by a second, lower-priority interrupt at a
seeded random point of its tick (the seed differs per joint), the background in thread mode.
Besides bit-exactness the run must show no late tick, no frame the background had not taken
before the next tick, none undelivered, and a command latency within one tick plus the
background's worst case."""
import argparse
import json
import os
import struct
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402


# 4 ns of virtual time per instruction: 250 M instructions a second against the 25 MHz timers, the
# order of a 170 MHz M4's. The background's longest pass, a parameter commit's design (about
# 68,000 instructions in software double), then fits within a 3 kHz tick (83,000), as the host's
# fixed order assumes; a pass that did not is counted (late_frames) and fails the run.
ICOUNT_SHIFT = 2


def ticks(motor, can_tx):
    """Per tick: (tau_m raw, brake, state, fault), [frames as (id, len, flags, data)]."""
    out = []
    pos = 0
    for k in range(len(motor) // 8):
        tau, brake, state, fault, _ = struct.unpack_from("<iBBBB", motor, 8 * k)
        n = can_tx[pos]
        pos += 1
        frames = []
        for _ in range(n):
            fid, length, flags = struct.unpack_from("<HBB", can_tx, pos)
            frames.append((fid, length, flags, can_tx[pos + 4:pos + 4 + length].hex()))
            pos += 4 + length
        out.append(((tau, brake, state, fault), frames))
    return out, pos == len(can_tx)


def first_difference(a, b):
    names = ("tau_m_raw", "brake", "state", "fault")
    for k, ((ma, fa), (mb, fb)) in enumerate(zip(a, b)):
        for name, x, y in zip(names, ma, mb):
            if x != y:
                return f"tick {k}: {name} host {x} image {y}"
        if fa != fb:
            return f"tick {k}: frames host {fa} image {fb}"
    if len(a) != len(b):
        return f"tick count host {len(a)} image {len(b)}"
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--joint-vector", required=True)
    ap.add_argument("--image", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--joints", default="1,2,3,4,5,6,7")
    a = ap.parse_args()
    c = Checks()
    if not c.check(os.path.exists(a.image), f"no joint-board image at {a.image}: build the m4 preset first (tools/run build)"):
        c.finish()
    joints = [int(j) for j in a.joints.split(",") if j.strip()]
    c.check(len(joints) > 0, f"no joints to check in --joints {a.joints!r}")
    report = []

    def compare(name, d, seed):
        """The host build and the image over the vector in d: the report entry, or None."""
        host = subprocess.run([a.joint_vector, "replay", d, "host_"], capture_output=True, text=True)
        image = subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial", "none",
                                "-semihosting-config", "enable=on,target=native", "-icount", f"shift={ICOUNT_SHIFT}",
                                "-kernel", a.image, "-append", f"replay {d} {d}/m4_ {seed}"], capture_output=True, text=True, timeout=600)
        if not c.check(host.returncode == 0 and image.returncode == 0,
                       f"{name}: host rc {host.returncode} {host.stdout}{host.stderr} / image rc "
                       f"{image.returncode} {image.stdout}{image.stderr}"):
            return None
        missing = [f for f in (f"{d}/m4_motor.bin", f"{d}/m4_can_tx.bin") if not os.path.exists(f)]
        if not c.check(not missing, f"{name}: the image wrote no {missing}: {image.stdout}{image.stderr}"):
            return None
        lines = [l for l in (image.stdout + image.stderr).splitlines() if l.startswith("{")]
        image_summary = json.loads(lines[-1]) if lines else {}
        h, h_ok = ticks(open(f"{d}/host_motor.bin", "rb").read(), open(f"{d}/host_can_tx.bin", "rb").read())
        m, m_ok = ticks(open(f"{d}/m4_motor.bin", "rb").read(), open(f"{d}/m4_can_tx.bin", "rb").read())
        diff = first_difference(h, m)
        entry = {"vector": name, "ticks": len(h), "frames_out": sum(len(t[1]) for t in h),
                 "states_seen": sorted({t[0][2] for t in h}), "faults_seen": sorted({t[0][3] for t in h}),
                 "bit_exact": diff is None and h_ok and m_ok, "seed": seed,
                 "image_stack_used_bytes": image_summary.get("stack_used_bytes"),
                 "frames_delivered_by_interrupt": image_summary.get("frames_delivered"),
                 "command_latency_worst_ticks": image_summary.get("command_latency_worst_counts", 0) / image_summary.get("tick_counts", 1),
                 "background_worst_ticks": image_summary.get("background_worst_counts", 0) / image_summary.get("tick_counts", 1)}
        report.append(entry)
        runtime = {k: image_summary.get(k) for k in ("overruns", "late_frames", "frames_never_delivered", "ticks_missed")}
        c.check(all(v == 0 for v in runtime.values()), f"{name}: the image's runtime was late or lost frames: {runtime}")
        c.check(image_summary.get("frames_delivered", 0) > 0, f"{name}: no frame came through the receive interrupt")
        c.check(image_summary.get("command_latency_worst_counts", 1 << 30) <=
                image_summary.get("tick_counts", 0) + image_summary.get("background_worst_counts", 0),
                f"{name}: a command's latency above one tick plus the background's worst: {image_summary}")
        c.check(diff is None and h_ok and m_ok, f"{name}: first difference: {diff or 'a truncated can_tx stream'}")
        return entry

    for joint in joints:
        d = os.path.join(a.work, f"joint{joint}")
        os.makedirs(d, exist_ok=True)
        rec = subprocess.run([a.joint_vector, "record", d, str(joint)], capture_output=True, text=True)
        if not c.check(rec.returncode == 0, f"joint {joint}: record failed: {rec.stderr}"):
            continue
        recorded = json.loads(rec.stdout)
        entry = compare(f"joint {joint}", d, 1000 + joint)
        if entry is None:
            continue
        entry["frames_rejected_in_sim"] = recorded["frames_rejected"]
        # The vector must exercise what the issue names: enable, a watchdog expiry, a fault, rejects.
        c.check(entry["ticks"] >= 3000 and {2, 3, 4}.issubset(set(entry["states_seen"])) and {1, 7}.issubset(set(entry["faults_seen"]))
                and recorded["frames_rejected"] > 0, f"joint {joint}: the vector does not cover enable, safe stop, fault, rejects: {entry}")
    # The scripted vectors (joint_vector synth): what the recorded run never reaches, on CAN FD and classic.
    for bus, seed in (("fd", 77), ("classic", 78)):
        d = os.path.join(a.work, f"synth_{bus}")
        os.makedirs(d, exist_ok=True)
        rec = subprocess.run([a.joint_vector, "synth", d, bus], capture_output=True, text=True)
        if not c.check(rec.returncode == 0, f"synth {bus}: failed: {rec.stderr}"):
            continue
        covered = json.loads(rec.stdout)
        entry = compare(f"synth {bus}", d, seed)
        if entry is None:
            continue
        entry["covered"] = covered
        # Every sensor fault (3 full scale, 4 encoder, 5 over-speed, 6 bus-off, 3 again the residual),
        # a version mismatch (2), the clamps and the rate limit, a set applied (1), aborted (2) and
        # refused (16 + the rule), and on FD a scope capture uploaded.
        c.check(covered["injected_faults"] == [3, 4, 5, 6, 3] and 2 in covered["faults"],
                f"synth {bus}: not every sensor fault and the version mismatch: {covered}")
        c.check(covered["u_clamped"] and covered["rate_limited"] and covered["motor_clamped"], f"synth {bus}: a clamp not reached: {covered}")
        c.check({1, 2}.issubset(set(covered["ack_statuses"])) and any(s >= 16 for s in covered["ack_statuses"]),
                f"synth {bus}: a parameter set not applied, aborted and refused: {covered}")
        if bus == "fd":
            c.check(covered["scope_data_frames"] > 0, f"synth fd: no scope upload: {covered}")
    print(json.dumps({"vectors": report}))
    c.finish()


if __name__ == "__main__":
    sys.exit(main())
