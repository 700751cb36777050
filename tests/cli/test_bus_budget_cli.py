#!/usr/bin/env python3
"""flexctl bus-budget and flexctl dbc, run as a user runs them. The budget is checked against
worst-case frame lengths computed here from the frame formats of ISO 11898-1:2015 (field by
field, below) and the payloads of the committed DBC, not against the tool's other outputs: the
bits of every frame, the bus time of a cycle, the load and the highest rates; the 60 % goal of
the default CAN FD bus; a classic bus; clear errors for bad bus sections."""
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

flexctl, source = sys.argv[1], sys.argv[2]
default_yaml = os.path.join(source, "config", "robots", "lwr7", "robot.yaml")
dbc_path = os.path.join(source, "common", "protocol", "flexjoint.dbc")
c = Checks()

# --- Worst-case frame lengths (base format, 11-bit identifier), bit by bit ---
# Bit stuffing: after 5 equal bits a complementary bit; that bit starts the next run, so a
# stuffed region of L bits carries at most 1 + (L - 5) // 4 = (L - 1) // 4 stuff bits (L >= 5).
def stuff_bits(stuffed):
    return (stuffed - 1) // 4


CLASSIC_STUFFED = {"SOF": 1, "identifier": 11, "RTR": 1, "IDE": 1, "r0": 1, "DLC": 4, "CRC": 15}  # + data
CLASSIC_TAIL = {"CRC delimiter": 1, "ACK slot": 1, "ACK delimiter": 1, "EOF": 7, "IFS": 3}


def classic_bits(n):
    stuffed = sum(CLASSIC_STUFFED.values()) + 8 * n
    return stuffed + stuff_bits(stuffed) + sum(CLASSIC_TAIL.values())


FD_ARBITRATION = {"SOF": 1, "identifier": 11, "RRS": 1, "IDE": 1, "FDF": 1, "res": 1, "BRS": 1}  # nominal rate
FD_CONTROL = {"ESI": 1, "DLC": 4}  # data rate, dynamically stuffed with the data
FD_TAIL = {"CRC delimiter": 1, "ACK slot": 1, "ACK delimiter": 1, "EOF": 7, "IFS": 3}  # nominal rate
STUFF_COUNT = 4  # 3-bit Gray-coded count + parity


def fd_bits(n):
    """(nominal, data) bits of an FD frame with the bit-rate switch and n payload bytes."""
    arbitration = sum(FD_ARBITRATION.values())
    dynamic = arbitration + sum(FD_CONTROL.values()) + 8 * n  # SOF to the end of the data
    crc = 17 if n <= 16 else 21
    # Fixed stuff bits: one before the stuff count, then one after every 4 bits of count + CRC.
    fixed = 1 + (STUFF_COUNT + crc - 1) // 4
    # The worst pattern stuffs after bits 5, 9, 13, 17, ...: three inside the arbitration phase;
    # the one after bit 17 (BRS) follows the switch to the data rate (ISO 11898-1: at BRS's sample
    # point). The budget counts that one at the nominal rate (bus_timing.hpp: "those in the first
    # 17 bits"), an upper bound by one nominal minus one data bit: checked below as such.
    in_arbitration = (arbitration - 2) // 4
    nominal = arbitration + in_arbitration + sum(FD_TAIL.values())
    data = sum(FD_CONTROL.values()) + 8 * n + (stuff_bits(dynamic) - in_arbitration) + STUFF_COUNT + crc + fixed
    return nominal, data


# The formula against the literature: a classic 8-byte frame is at most 135 bits (Davis, Burns,
# Bril, Lukkien, "Controller Area Network (CAN) schedulability analysis", 2007).
c.check(classic_bits(8) == 135, f"classic 8-byte worst case {classic_bits(8)} bits, not 135")

# Payloads from the committed DBC (BO_ ID NAME: LENGTH SENDER).
dbc_text = open(dbc_path).read()
dbc = {int(m.group(1)): (m.group(2), int(m.group(3))) for m in re.finditer(r"^BO_ (\d+) (\w+): (\d+) ", dbc_text, re.M)}
c.check(len(dbc) > 0, "the DBC lists messages")
# Sporadic frames (README "CAN protocol": faults, parameters, heartbeats, control), one of which
# the budget reserves per cycle: its largest.
SPORADIC = re.compile(r"^(control|emergency_\d|param_ack_\d|param_write_\d|node_heartbeat|joint_heartbeat_\d)$")
largest_sporadic = max((length for name, length in dbc.values() if SPORADIC.match(name)), default=0)
c.check(largest_sporadic > 0, "the DBC has sporadic messages")


def run(*args):
    return subprocess.run([flexctl, *args], capture_output=True, text=True)


def robot_with_bus(bus_text):
    text = open(default_yaml).read().replace("urdf: lwr7.urdf", "urdf: " + os.path.join(source, "config/robots/lwr7/lwr7.urdf"))
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(text + "\n" + bus_text)
    f.close()
    return f.name


def check_budget(b, fd, nominal_bps, data_bps, rate_hz, cyclic_names):
    """Every frame's bits and time, the cycle's time, load and rates, computed here."""
    c.check(b["format"] == ("fd" if fd else "classic"), f"format {b['format']}")
    names = sorted(dbc.get(f["id"], ("?", 0))[0] for f in b["frames"] if f["cyclic"])
    c.check(names == sorted(cyclic_names), f"cyclic frames {names}, expected {sorted(cyclic_names)}")
    reserve = [f for f in b["frames"] if not f["cyclic"]]
    c.check(len(reserve) == 1, f"one reserve frame (sporadic_reserve_frames: 1): {len(reserve)}")
    total_s = 0.0
    for f in b["frames"]:
        n = dbc[f["id"]][1] if f["cyclic"] else largest_sporadic
        c.check(f["payload_bytes"] == n, f"{f['name']}: {f['payload_bytes']} bytes, the DBC {n}")
        if fd:
            nominal, data = fd_bits(n)
            budget_nominal = nominal + 1  # the stuff bit after BRS at the nominal rate (see fd_bits)
            exact_s = nominal / nominal_bps + data / data_bps
            bound_s = budget_nominal / nominal_bps + (data - 1) / data_bps
            c.check(f["worst_case_bits"] == nominal + data, f"{f['name']}: {f['worst_case_bits']} bits, expected {nominal + data}")
            c.check(f["nominal_bits"] == budget_nominal and f["data_bits"] == data - 1,
                    f"{f['name']}: {f['nominal_bits']} nominal + {f['data_bits']} data bits, expected {budget_nominal} + {data - 1}")
            c.check(f["worst_case_time_s"] >= exact_s, f"{f['name']}: {f['worst_case_time_s']} s below the worst case {exact_s} s")
        else:
            bits = classic_bits(n)
            bound_s = bits / nominal_bps
            c.check(f["worst_case_bits"] == bits and f["data_bits"] == 0, f"{f['name']}: {f['worst_case_bits']} bits, expected {bits}")
        c.check(abs(f["worst_case_time_s"] - bound_s) <= 1e-12 * bound_s, f"{f['name']}: {f['worst_case_time_s']} s, expected {bound_s} s")
        total_s += bound_s
    c.check(abs(b["worst_case_bus_time_s"] - total_s) <= 1e-12 * total_s, f"bus time {b['worst_case_bus_time_s']} s, expected {total_s} s")
    c.check(abs(b["load"] - total_s * rate_hz) <= 1e-12, f"load {b['load']}, expected {total_s * rate_hz}")
    c.check(abs(b["max_rate_hz"] - 1.0 / total_s) <= 1e-9 / total_s, f"max rate {b['max_rate_hz']} Hz, expected {1 / total_s}")
    c.check(abs(b["max_rate_at_load_limit_hz"] - b["load_limit"] / total_s) <= 1e-9 / total_s,
            f"max rate at the limit {b['max_rate_at_load_limit_hz']} Hz, expected {b['load_limit'] / total_s}")
    return total_s * rate_hz


JOINTS = 7
r = run("bus-budget", "--json")
if c.check(r.returncode == 0, "bus-budget --json exit code: " + r.stderr):
    b = json.loads(r.stdout)
    c.check(b["cycle_rate_hz"] == 1000.0, "1 kHz node")
    load = check_budget(b, True, 1e6, 5e6, 1000.0, ["command"] + [f"state_{j}" for j in range(1, JOINTS + 1)])
    c.check(load <= 0.6, "CAN FD 1/5 Mbit/s, 7 joints at 1 kHz within 60 %%: %.3f" % load)

    c.check(b["fits"] is True and r.stderr == "", f"the default bus fits, no warning: {r.stderr!r}")

# The text: one line per frame, its identifier in hex as everywhere else (0x020, not 32).
r = run("bus-budget")
if c.check(r.returncode == 0, "bus-budget (text): " + r.stderr):
    rows = [(line[:44].strip(), line[44:].split()[0]) for line in r.stdout.splitlines()[2:] if line and not line.startswith("worst-case")]
    c.check([row[0] for row in rows] == [f["name"] for f in b["frames"]], f"a text row per frame: {[row[0] for row in rows]}")
    c.check([row[1] for row in rows] == ["0x%03X" % f["id"] for f in b["frames"]] == [f["id_hex"] for f in b["frames"]],
            f"identifiers in hex: {[row[1] for row in rows]}")

# --set, as the other commands take it: the node at 500 Hz halves the load.
r = run("bus-budget", "--set", "robot.node_rate_hz=500", "--json")
if c.check(r.returncode == 0, "bus-budget --set robot.node_rate_hz=500: " + r.stderr):
    half = json.loads(r.stdout)
    c.check(half["cycle_rate_hz"] == 500.0 and abs(half["load"] - b["load"] / 2) <= 1e-12, f"500 Hz: load {half['load']}")
r = run("bus-budget", "--set", "robot.node_rate_hz=-1")
c.check(r.returncode != 0 and "--set robot.node_rate_hz=-1" in r.stderr, f"a bad --set is refused and named: {r.stderr!r}")

classic = robot_with_bus("bus:\n  format: classic\n  nominal_bitrate_bps: 1000000\n")
r = run("bus-budget", "--config", classic, "--json")
if c.check(r.returncode == 0, "classic: " + r.stderr):
    cb = json.loads(r.stdout)
    load = check_budget(cb, False, 1e6, 1e6, 1000.0, [f"command_part_{k}" for k in (1, 2, 3)] +
                        [f"state_{p}_{j}" for p in "ab" for j in range(1, JOINTS + 1)])
    c.check(load > 1.0, f"classic CAN cannot carry 7 joints at 1 kHz: load {load}")
    c.check(cb["fits"] is False and "the node cycle does not fit on this bus" in r.stderr, f"flagged: {cb['fits']} {r.stderr!r}")

bad = robot_with_bus("bus:\n  format: ethernet\n")
r = run("bus-budget", "--config", bad)
c.check(r.returncode != 0 and "bus.format" in r.stderr and bad in r.stderr, "bad format names file and key: " + r.stderr)
bad = robot_with_bus("bus:\n  nominal_bitrate_bps: 5000000\n")
r = run("bus-budget", "--config", bad)
c.check(r.returncode != 0 and "nominal_bitrate_bps" in r.stderr, "nominal rate above 1 Mbit/s refused: " + r.stderr)

r = run("dbc")
c.check(r.returncode == 0 and r.stdout == dbc_text, "flexctl dbc prints the committed DBC")
c.finish()
