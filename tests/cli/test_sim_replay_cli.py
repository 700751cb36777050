#!/usr/bin/env python3
"""Every CAN log that `flexctl sim` writes replays bit-exactly, through the command line, into the
node and into every joint board: every scenario (`flexctl sim --list`), every run of it. A run that
injects a fault (its figures' fault_injected_at_s) replays bit-exactly up to the fault: either the
whole log, or the first mismatch the replay names lies at or after the injection.

Usage: test_sim_replay_cli.py FLEXCTL [SCENARIO ...] [--shard K/N] [--table FILE.md]
(default: every scenario; --shard K/N: those of `flexctl sim --list` whose index is K modulo N, so
that N ctest entries share them across cores; --table writes the replay table of the issue's
closing note)."""
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

args = sys.argv[1:]
table_path = None
if "--table" in args:
    k = args.index("--table")
    table_path = args[k + 1]
    del args[k:k + 2]
shard = None
if "--shard" in args:
    k = args.index("--shard")
    shard = tuple(int(x) for x in args[k + 1].split("/"))
    del args[k:k + 2]
flexctl, wanted = args[0], args[1:]
c = Checks()


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True)


def log_times_s(path):
    """The timestamps of a candump -L log, one per frame, in seconds."""
    times = []
    with open(path) as fh:
        for line in fh:
            m = re.match(r"\((\d+)\.(\d+)\)", line)
            if m:
                times.append(int(m.group(1)) + int(m.group(2)) / 10 ** len(m.group(2)))
    return times


def runs_of(out, summary):
    """(name, log path, fault time or None) of every run that wrote a CAN log."""
    if "runs" not in summary:
        if "can_logs" not in summary:
            return []
        return [("", os.path.join(out, summary["can_logs"][0]), summary.get("fault_injected_at_s"))]
    return [(r["name"], os.path.join(out, r["can_log"]), r["fault_injected_at_s"])
            for r in summary["runs"] if r["can_log"] is not None]


scenarios = [line.split(":")[0] for line in run([flexctl, "sim", "--list"]).stdout.splitlines()]
c.check(len(scenarios) >= 8, f"flexctl sim --list names the scenarios: {scenarios}")
rows = []
if shard is not None:
    scenarios = [name for i, name in enumerate(scenarios) if i % shard[1] == shard[0]]
    c.check(len(scenarios) >= 1, f"shard {shard[0]}/{shard[1]} has scenarios: {scenarios}")
for scenario in wanted or scenarios:
    out = os.path.join(tempfile.mkdtemp(), scenario)
    r = run([flexctl, "sim", "--scenario", scenario, "--out", out, "--no-plots"])
    c.check(r.returncode == 0, f"flexctl sim --scenario {scenario}: exit {r.returncode}: {r.stderr[-2000:]}")
    if r.returncode != 0:
        continue
    summary = json.load(open(os.path.join(out, "summary.json")))
    joints = summary["robot"]["joints"]
    cycle_s = 1.0 / summary["robot"]["node_rate_hz"]
    logs = runs_of(out, summary)
    c.check(len(logs) > 0, f"{scenario}: over CAN (the default) it writes a CAN log")
    for name, log, fault_s in logs:
        where = f"{scenario}/{name}" if name else scenario
        times = log_times_s(log)
        row = [where, fault_s]
        for into in [["node"]] + [["joint", str(j)] for j in range(1, joints + 1)]:
            rr = run([flexctl, "replay", log, "--into"] + into)
            try:
                result = json.loads(rr.stdout)
            except ValueError:
                c.check(False, f"{where} into {' '.join(into)}: no JSON: {rr.stdout} {rr.stderr}")
                row.append("error")
                continue
            c.check(rr.returncode == (0 if result["bit_exact"] else 1), f"{where}: exit status follows bit_exact")
            if result["bit_exact"]:
                row.append("bit-exact")
                continue
            frame, mismatch_s = result["first_mismatch_frame"], result["first_mismatch_t_s"]
            if frame is not None:
                c.check(abs(times[frame] - mismatch_s) < 1e-9, f"{where}: the named frame {frame} is at {mismatch_s} s")
            # The fault's time is when its first frame ended on the bus (the first lost frame, for
            # loss); the cycle that sent that frame, or the last frame that matched before it, may
            # be named: up to one node cycle earlier.
            up_to_fault = fault_s is not None and mismatch_s is not None and mismatch_s >= fault_s - cycle_s - 1e-9
            c.check(up_to_fault, f"{where} into {' '.join(into)}: bit-exact "
                    + (f"up to the fault at {fault_s} s" if fault_s is not None else "(no fault injected)")
                    + f"; first mismatch at {mismatch_s} s: {result['first_mismatch']}")
            place = f"frame {frame}, {mismatch_s:.6f} s" if frame is not None else f"after {mismatch_s:.6f} s"
            row.append(f"to the fault ({place})" if up_to_fault else "MISMATCH")
        rows.append(row)
        print(" | ".join(str(x) for x in row), flush=True)

if table_path:
    with open(table_path, "w") as fh:
        fh.write("| run | fault at (s) | node | " + " | ".join(f"joint {j}" for j in range(1, 8)) + " |\n")
        fh.write("|---" * 10 + "|\n")
        for row in rows:
            fh.write("| " + " | ".join("-" if x is None else str(x) for x in row) + " |\n")
c.finish()
