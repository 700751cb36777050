#!/usr/bin/env python3
"""The E2E CRC as the DBC states it, implemented from nothing but the comment text of the committed
common/protocol/flexjoint.dbc (its CM_ SG_ ... e2e_crc "..." lines: width, polynomial, init,
reflection, xor-out, the bytes and their order, where the CRC sits), then checked on frames the
project encoded: a log with frames of every identifier (tests/trace/every_frame_log.cpp: classic
and FD, every CRC, CRCs inside the payload) and the CAN log `flexctl sim` writes. A corrupted
frame must fail the check. Also: the VAL_ tables name state, fault, command and mode.

    test_dbc_crc_cli.py FLEXCTL EVERY_FRAME_LOG SOURCE_DIR"""
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

flexctl, every_frame_log, source = sys.argv[1], sys.argv[2], sys.argv[3]
dbc_text = open(os.path.join(source, "common", "protocol", "flexjoint.dbc")).read()
c = Checks()

# --- The recipe, from the comments only ---
HEX = r"0x([0-9A-Fa-f]+)"
PARAMS = re.compile(r"width (\d+) bits, polynomial " + HEX + r" \(normal form[^)]*\), init " + HEX +
                    r", (input bytes reflected, output reflected|input not reflected, output not reflected), xor-out " +
                    HEX + r"; check value " + HEX + r" over the 9 ASCII bytes 123456789")
IDENT = re.compile(r"the frame identifier " + HEX + r" as 2 bytes, low byte first")
RANGE = re.compile(r"then payload (?:bytes (\d+) to (\d+)|byte (\d+))")
STORED = re.compile(r"The result is stored (?:little-endian \(low byte first\) in payload bytes (\d+) to (\d+)|in payload byte (\d+))")


def span(groups):
    a, b, single = groups
    return (int(single), int(single)) if single is not None else (int(a), int(b))


recipes = {}  # identifier -> dict
for m in re.finditer(r'^CM_ SG_ (\d+) e2e_crc "([^"]*)";', dbc_text, re.M):
    text = m.group(2)
    p, ident, stored = PARAMS.search(text), IDENT.search(text), STORED.search(text)
    if not c.check(p and ident and stored, f"CM_ SG_ {m.group(1)} e2e_crc: the comment states parameters, bytes and place: {text}"):
        continue
    in_text = int(ident.group(1), 16)
    c.check(in_text == int(m.group(1)), f"the comment of {m.group(1)} names identifier {in_text:#x}")
    recipes[int(m.group(1))] = {
        "width": int(p.group(1)), "poly": int(p.group(2), 16), "init": int(p.group(3), 16),
        "reflected": p.group(4).startswith("input bytes reflected"), "xor_out": int(p.group(5), 16),
        "check": int(p.group(6), 16),
        "ranges": [span(r.groups()) for r in RANGE.finditer(text)], "stored": span(stored.groups())}
c.check(len(recipes) == len(re.findall(r"^BO_ ", dbc_text, re.M)), f"every message's e2e_crc has its comment: {len(recipes)}")


def reflect(v, bits):
    return int(format(v, f"0{bits}b")[::-1], 2)


def crc(r, data):
    """The Rocksoft model, bit by bit, from the stated parameters."""
    w = r["width"]
    top, mask = 1 << (w - 1), (1 << w) - 1
    reg = r["init"]
    for byte in data:
        reg ^= (reflect(byte, 8) if r["reflected"] else byte) << (w - 8)
        for _ in range(8):
            reg = ((reg << 1) ^ r["poly"]) & mask if reg & top else (reg << 1) & mask
    if r["reflected"]:
        reg = reflect(reg, w)
    return reg ^ r["xor_out"]


for name, width in (("CRC-8", 8), ("CRC-16", 16), ("CRC-32", 32)):
    r = next((r for r in recipes.values() if r["width"] == width), None)
    if c.check(r is not None, f"a {name} in the DBC"):
        c.check(crc(r, b"123456789") == r["check"], f"{name} from the comment gives its own check value {r['check']:#x}")


def crc_ok(ident, data):
    r = recipes[ident]
    covered = bytes([ident & 0xFF, ident >> 8]) + b"".join(data[a:b + 1] for a, b in r["ranges"])
    first, last = r["stored"]
    return crc(r, covered) == int.from_bytes(data[first:last + 1], "little")


LINE = re.compile(r"^\(\d+\.\d+\) \S+ ([0-9A-F]{3})#(#[0-9A-F])?([0-9A-F]*)$")


def check_log(path, what, every_identifier):
    checked, by_width, seen, bad = 0, {}, set(), []
    for line in open(path):
        m = LINE.match(line.strip())
        if not m:
            continue
        ident, data = int(m.group(1), 16), bytes.fromhex(m.group(3))
        if ident not in recipes:
            continue
        checked += 1
        seen.add(ident)
        by_width[recipes[ident]["width"]] = by_width.get(recipes[ident]["width"], 0) + 1
        if not crc_ok(ident, data):
            bad.append(line.strip())
    c.check(checked > 0, f"{what}: frames checked")
    c.check(not bad, f"{what}: {len(bad)} of {checked} frames fail the CRC as the DBC states it, e.g. {bad[:3]}")
    if every_identifier:
        c.check(seen == set(recipes), f"{what}: every identifier of the DBC: missing {sorted(set(recipes) - seen)}")
        c.check(set(by_width) == {8, 16, 32}, f"{what}: frames of every CRC width: {by_width}")
    return checked, by_width


# Frames of every identifier, encoded by the codec.
work, m = tempfile.mkdtemp(), None
log = os.path.join(work, "every_frame.log")
with open(log, "w") as f:
    r = subprocess.run([every_frame_log, "4"], stdout=f, stderr=subprocess.PIPE, text=True)
if c.check(r.returncode == 0, "every_frame_log: " + r.stderr):
    n, widths = check_log(log, "every identifier", True)
    print(f"every identifier: {n} frames, by CRC width {widths}")
    # A corrupted frame fails: the check can fail (one bit of the payload; the identifier).
    m = next((m for m in map(LINE.match, open(log).read().splitlines()) if m and int(m.group(1), 16) in recipes), None)
if c.check(r.returncode == 0 and m is not None, "a frame with a stated CRC to corrupt"):
    ident, data = int(m.group(1), 16), bytearray(bytes.fromhex(m.group(3)))
    c.check(crc_ok(ident, bytes(data)), "the first frame passes")
    data[0] ^= 0x01
    c.check(not crc_ok(ident, bytes(data)), "a flipped payload bit fails the CRC")
    data[0] ^= 0x01
    r0 = recipes[ident]
    covered = bytes([(ident + 1) & 0xFF, (ident + 1) >> 8]) + b"".join(bytes(data)[a:b + 1] for a, b in r0["ranges"])
    first, last = r0["stored"]
    c.check(crc(r0, covered) != int.from_bytes(bytes(data)[first:last + 1], "little"),
            "the same payload under another identifier fails the CRC (the identifier is covered)")

# The simulator's own log.
out = os.path.join(work, "sim")
r = subprocess.run([flexctl, "sim", "--scenario", "joint-silent", "--out", out, "--no-plots"], capture_output=True, text=True)
logs = sorted(os.path.join(d, f) for d, _, files in os.walk(out) for f in files if f.endswith(".log"))
if c.check(r.returncode == 0 and logs, f"flexctl sim --scenario joint-silent wrote a CAN log: {r.returncode} {r.stderr[-500:]}"):
    n, widths = check_log(logs[0], "flexctl sim joint-silent " + os.path.basename(logs[0]), False)
    c.check(16 in widths and 32 in widths, f"the simulator's log has CRC-16 and CRC-32 frames: {widths}")
    print(f"simulator log {logs[0]}: {n} frames, by CRC width {widths}")

# VAL_ tables for the enumerated signals.
VAL = {m.group(1, 2): dict((int(v), n) for v, n in re.findall(r'(\d+) "([^"]*)"', m.group(3)))
       for m in re.finditer(r"^VAL_ (\d+) (\w+) (.*) ;$", dbc_text, re.M)}
for key, value, name in ((("257", "state"), 3, "safe_stop"), (("257", "fault"), 1, "command_timeout"),
                         (("2", "command"), 1, "enable"), (("32", "mode"), 2, "damp"), (("289", "state"), 4, "fault")):
    c.check(VAL.get(key, {}).get(value) == name, f"VAL_ {key[0]} {key[1]}: {value} is {name}: {VAL.get(key)}")
c.finish()
