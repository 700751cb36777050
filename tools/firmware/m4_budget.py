#!/usr/bin/env python3
"""The joint-board image's budgets as JSON: flash and static RAM (arm-none-eabi-size), the stack
(painted at reset and measured at the end of a run under QEMU, beside the largest frames of
-fstack-usage), and instructions per torque-loop tick on the M4.

Instructions are counted exactly: QEMU runs the image with `-icount shift=5`, so every guest
instruction advances virtual time by a fixed step and SysTick counts about 0.8 instruction per
step, fine enough to time one call of each context. The image times the control interrupt's
work over 3000 ticks back to back, then each context per call (worst and total) in a 1 kHz node
run and in a stress run through every state and fault, and calibrates the ratio on a loop of
known length (subs + bne, 200000 instructions). The node cycles that also send the board's
heartbeat are reported apart (issue_targets_missed: not asserted).

  m4_budget.py --image joint-board-mps2.elf [--test-image joint-board-mps2-test.elf] [--check]
Flash and static RAM are the product image's (--image); the instruction and stack figures come
from the test image (the same firmware and runtime with the budget mode; by default the one
beside --image). The images an update carries (joint-board-mps2-slot*.elf beside --image, each
with the bootloader's mode only) are held to the same flash goal and forbidden symbols.
--check also fails (exit 1) if a goal is missed (flash 32 KiB, static RAM 8 KiB, stack 2 KiB,
300 instructions per plain tick; worst cases: control interrupt 400, receive interrupt 60 per
frame, background 800 per node cycle; the whole board 600 per tick on average) or the image links
malloc, free, operator new or delete, or exception support."""
import argparse
import glob
import json
import os
import re
import subprocess
import sys

# --check counts with the tests' shared helper (a check that checks nothing fails).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "support"))
from checks import Checks  # noqa: E402

FORBIDDEN = {
    "malloc": "malloc", "free": "free", "calloc": "calloc", "realloc": "realloc", "_malloc_r": "malloc",
    "_free_r": "free", "_Znwj": "operator new", "_Znaj": "operator new[]", "_ZdlPv": "operator delete",
    "_ZdaPv": "operator delete[]", "_ZdlPvj": "operator delete (sized)", "__cxa_throw": "exceptions",
    "__cxa_allocate_exception": "exceptions", "__cxa_begin_catch": "exceptions", "__gxx_personality_v0": "exceptions",
    "_Unwind_Resume": "exceptions", "__cxa_pure_virtual": "pure virtual call handler",
}
# 32 ns of virtual time per instruction: SysTick's 25 MHz count (40 ns) resolves 0.8 instruction,
# fine enough to time one interrupt; the spin calibrates the ratio whatever it is.
ICOUNT_SHIFT = 5
GOALS = {"flash_bytes": 32 * 1024, "ram_static_bytes": 8 * 1024, "stack_used_bytes": 2 * 1024,
         "instructions_per_tick": 300,
         # Issue 14's worst cases per context, met and asserted:
         "rx_per_frame_worst_instructions": 60,
         "control_worst_instructions": 400,
         # a node cycle's command decoded (inbox, E2E), its state encoded, three ticks' passes
         "background_per_node_cycle_worst_instructions": 800,
         "instructions_per_tick_with_protocol": 600}


# Reported beside the figures, not asserted: the node cycles that also carry the board's heartbeat
# (one in 100) against the same 800.
TARGETS = {"background_per_heartbeat_node_cycle_worst_instructions": 800}


def contexts(b, per_count):
    """Worst and mean instructions per context from the image's counts."""
    out = {}
    for run_name in ("cycle", "stress"):
        for ctx in ("rx", "control", "background"):
            key = f"{run_name}_{ctx}"
            calls = max(1, b[f"{key}_calls"])
            out[key] = {"worst": b[f"{key}_worst_counts"] * per_count, "mean": b[f"{key}_total_counts"] * per_count / calls,
                        "calls": b[f"{key}_calls"]}
        out[f"{run_name}_background_per_node_cycle"] = {"worst": b[f"{run_name}_node_background_worst_counts"] * per_count}
    # A full ring of commands in one tick: the receive interrupt's copies and the background's pass.
    out["burst_of_commands"] = {"frames": b["burst_frames"], "rx_total": b["burst_rx_total_counts"] * per_count,
                                "background_total": b["burst_background_total_counts"] * per_count}
    # The node cycles that also send the board's heartbeat (one in 100 ms), apart.
    out["cycle_background_per_node_cycle_with_heartbeat"] = {"worst": b["cycle_node_background_heartbeat_worst_counts"] * per_count}
    for ring in ("rx_room", "rx_full"):
        out[ring.replace("rx_full", "rx_full_ring").replace("rx_room", "rx_ring_with_room")] = {
            "worst": b[f"{ring}_worst_counts"] * per_count, "mean": b[f"{ring}_total_counts"] * per_count / max(1, b[f"{ring}_calls"])}
    return out


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, check=True, **kw).stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--image", required=True)
    ap.add_argument("--test-image", help="default: joint-board-mps2-test.elf beside --image")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    c = Checks()
    if not os.path.exists(a.image):
        print(json.dumps({"error": f"no image at {a.image}: build the m4 preset (tools/run build)"}))
        if a.check:
            c.check(False, f"no image at {a.image}")
            c.finish()
        return 1
    text, data, bss = map(int, run(["arm-none-eabi-size", a.image]).splitlines()[1].split()[:3])
    symbols = {}
    for line in run(["arm-none-eabi-nm", a.image]).splitlines():
        parts = line.split()  # [address] type name
        if len(parts) == 3:
            symbols[parts[2]] = parts[0]
        elif len(parts) == 2:
            symbols[parts[1]] = None  # undefined: referenced, not defined
    stack_reserved = int(symbols["__stack_top"], 16) - int(symbols["__stack_bottom"], 16)
    linked = sorted({what for name, what in FORBIDDEN.items() if name in symbols})
    slot_flash, slot_linked = {}, {}
    for slot in sorted(glob.glob(os.path.join(os.path.dirname(a.image), "joint-board-mps2-slot*.elf"))):
        st, sd = map(int, run(["arm-none-eabi-size", slot]).splitlines()[1].split()[:2])
        names = {line.split()[-1] for line in run(["arm-none-eabi-nm", slot]).splitlines() if line.split()}
        slot_flash[os.path.basename(slot)] = st + sd
        slot_linked[os.path.basename(slot)] = sorted({what for name, what in FORBIDDEN.items() if name in names})
    test_image = a.test_image or os.path.join(os.path.dirname(a.image), "joint-board-mps2-test.elf")
    if not os.path.exists(test_image):
        print(json.dumps({"error": f"no test image at {test_image}: build the m4 preset (tools/run build)"}))
        if a.check:
            c.check(False, f"no test image at {test_image}")
            c.finish()
        return 1
    p = subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial", "none",
                        "-semihosting-config", "enable=on,target=native", "-icount", f"shift={ICOUNT_SHIFT}", "-kernel", test_image,
                        "-append", "budget"], capture_output=True, text=True, timeout=120)
    lines = [l for l in (p.stdout + p.stderr).splitlines() if l.startswith("{")]
    if p.returncode != 0 or not lines:
        print(json.dumps({"error": f"the image's budget run failed (rc {p.returncode}): {p.stdout}{p.stderr}"}))
        if a.check:
            c.check(False, f"the image's budget run failed (rc {p.returncode})")
            c.finish()
        return 1
    b = json.loads(lines[-1])
    per_count = b["spin_instructions"] / b["spin_counts"]
    frames = []
    for su in glob.glob(os.path.join(os.path.dirname(a.image), "**", "*.su"), recursive=True):
        for line in open(su):
            m = re.match(r"(.*)\t(\d+)\t(\S+)", line.strip())
            if m:
                frames.append({"function": m.group(1).split(":", 3)[-1][:160], "bytes": int(m.group(2)), "kind": m.group(3)})
    frames.sort(key=lambda f: -f["bytes"])
    result = {
        "image": os.path.basename(a.image),
        "test_image": os.path.basename(test_image),
        "flash_bytes": text + data,
        "slot_images_flash_bytes": slot_flash,
        "ram_static_bytes": data + bss - stack_reserved,
        "stack_reserved_bytes": stack_reserved,
        "stack_used_bytes": b["stack_used_bytes"],
        "stack_method": "painted at reset (0x5AA5C33C), deepest overwritten word after the budget run",
        "largest_stack_frames": frames[:5],
        "instructions_per_count": per_count,
        "instructions_per_tick": b["loop_counts"] * per_count / b["loop_ticks"],
        "instructions_per_tick_definition": "the control interrupt's work (JointApp::control_tick) enabled, no "
                                             "request or command: tau' filter, eq. (17), torque and rate limits, watchdog, "
                                             "supervision, state machine, telemetry",
        "instructions_per_tick_with_protocol": b["cycle_counts"] * per_count / b["cycle_ticks"],
        "with_protocol_definition": "the whole board (receive interrupt, background, control interrupt, background) "
                                    "mean over 3000 ticks at a 1 kHz node: a command frame decoded (CRC-32) and a "
                                    "state frame encoded (CRC-16) every third tick",
        "worst_tick_with_protocol_instructions": (b["cycle_rx_worst_counts"] + b["cycle_control_worst_counts"] +
                                                  b["cycle_background_worst_counts"]) * per_count,
        "contexts": contexts(b, per_count),
        "contexts_definition": "each context timed on its own, per call: rx = JointApp::receive (the CAN receive "
                               "interrupt's copy into the ring, per frame; rx_full_ring: into a full ring, counted "
                               "lost); control = JointApp::control_tick; background = background_receive + "
                               "background_after_tick per tick, and per node cycle (3 ticks). 'cycle': the 1 kHz "
                               "node run above; 'stress': boot, enable, a scope capture, a watchdog safe stop to "
                               "fault, a reset, a parameter set staged and committed (software double), a scope "
                               "upload, an enable, an encoder jump to fault",
        "decode_command_instructions": b["decode_command_counts"] * per_count / b["codec_runs"],
        "encode_state_instructions": b["encode_state_counts"] * per_count / b["codec_runs"],
        "codec_definition": "protocol::decode_command of a valid command frame (CRC-32P4, 20 bytes) and "
                            "protocol::encode_state (CRC-16, 12 bytes), each the mean of 300 calls",
        "instruction_method": f"QEMU -icount shift={ICOUNT_SHIFT} (a fixed virtual time per instruction); SysTick "
                              "calibrated on a loop of 200000 instructions (the measurement's own cost removed "
                              "per call)",
        "forbidden_symbols_linked": linked,
        "goals": GOALS,
    }
    ctx = result["contexts"]
    result["control_worst_instructions"] = max(ctx["cycle_control"]["worst"], ctx["stress_control"]["worst"])
    result["rx_per_frame_worst_instructions"] = max(ctx["cycle_rx"]["worst"], ctx["stress_rx"]["worst"], ctx["rx_full_ring"]["worst"])
    result["background_per_node_cycle_worst_instructions"] = ctx["cycle_background_per_node_cycle"]["worst"]
    missed = [k for k, limit in GOALS.items() if result[k] > limit]
    result["goals_missed"] = missed
    measured = {"background_per_heartbeat_node_cycle_worst_instructions": ctx["cycle_background_per_node_cycle_with_heartbeat"]["worst"]}
    result["issue_targets"] = TARGETS
    result["issue_targets_measured"] = measured
    result["issue_targets_missed"] = [k for k, limit in TARGETS.items() if measured[k] > limit]
    print(json.dumps(result, indent=1))
    if a.check:
        for k, limit in GOALS.items():
            c.check(result[k] <= limit, f"{k} {result[k]} above its goal {limit}")
        c.check(not linked, f"forbidden symbols linked: {linked}")
        c.check(len(slot_flash) == 2, f"the two slot images beside {a.image}: found {sorted(slot_flash)}")
        for name, size in slot_flash.items():
            c.check(size <= GOALS["flash_bytes"], f"{name}: flash {size} above its goal {GOALS['flash_bytes']}")
            c.check(not slot_linked[name], f"{name}: forbidden symbols linked: {slot_linked[name]}")
        c.finish()
    return 0


if __name__ == "__main__":
    sys.exit(main())
