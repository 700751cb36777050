#!/usr/bin/env python3
"""flexctl sim over the simulated CAN bus, as a user runs it: a scenario file with transport: can
(and bus loss), the summary's options, and clear errors for bad transport keys."""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

flexctl = sys.argv[1]
c = Checks()


def scenario_file(text):
    f = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
    f.write(text)
    f.close()
    return f.name


out = tempfile.mkdtemp()
path = scenario_file("scenario: free-motion\ntransport: can\nbus_loss_probability: 0.001\nseed: 3\n")
r = subprocess.run([flexctl, "sim", "--scenario", path, "--out", out, "--no-plots"], capture_output=True, text=True)
c.check(r.returncode == 0, "free-motion over CAN: " + r.stderr)
if r.returncode == 0:
    s = json.load(open(os.path.join(out, "summary.json")))
    c.check(s["options"]["transport"] == "can", "transport recorded")
    c.check(s["options"]["bus"]["loss_probability"] == 0.001, "loss recorded")
    c.check(s["loop"]["faulted_cycles"] == 0, "one lost frame in a thousand does not stop the node")
    c.check(s["max_energy_increase_J"] <= 1e-6 * s["initial_energy_J"], "V does not rise over CAN")

# The default transport is the simulated bus; --transport direct (or the file's key) runs in process.
for args, expected in (([], "can"), (["--transport", "direct"], "direct")):
    out = tempfile.mkdtemp()
    r = subprocess.run([flexctl, "sim", "--scenario", "free-motion", "--out", out,
                        "--no-plots"] + args, capture_output=True, text=True)
    c.check(r.returncode == 0, f"flexctl sim {args}: " + r.stderr)
    if r.returncode == 0:
        s = json.load(open(os.path.join(out, "summary.json")))
        c.check(s["options"]["transport"] == expected, f"transport {expected} by {args}: {s['options']['transport']}")
path = scenario_file("scenario: free-motion\n")
out = tempfile.mkdtemp()
r = subprocess.run([flexctl, "sim", "--scenario", path, "--out", out, "--no-plots"], capture_output=True, text=True)
c.check(r.returncode == 0 and json.load(open(os.path.join(out, "summary.json")))["options"]["transport"] == "can",
      "a scenario file without transport runs over the bus")
r = subprocess.run([flexctl, "sim", "--scenario", "impact", "--out", tempfile.mkdtemp(), "--transport", "ethercat"],
                   capture_output=True, text=True)
c.check(r.returncode != 0 and "--transport" in r.stderr, "a bad --transport is refused: " + r.stderr)

for text, key in (("scenario: impact\ntransport: ethercat\n", "'transport' must be direct or can"),
                  ("scenario: impact\nbus_loss_probability: 2\n", "'bus_loss_probability' must be in [0, 1]")):
    bad = scenario_file(text)
    r = subprocess.run([flexctl, "sim", "--scenario", bad, "--out", tempfile.mkdtemp()], capture_output=True, text=True)
    c.check(r.returncode != 0 and key in r.stderr and bad in r.stderr, "error names file and key: " + r.stderr)

# The README's example scenario file runs as it says, and takes its config's gains.
example = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "scenarios", "impact-soft.yaml")
out = tempfile.mkdtemp()
r = subprocess.run([flexctl, "sim", "--scenario", example, "--out", out, "--no-plots"], capture_output=True, text=True)
c.check(r.returncode == 0, "the example scenario file runs: " + r.stderr[-1000:])
if r.returncode == 0:
    s = json.load(open(os.path.join(out, "summary.json")))
    c.check(s["options"]["sensors"] == "modeled" and s["options"]["seed"] == 7, f"its overrides: {s['options']}")
    c.check("controller: section of" in s["gains"]["source"], f"its config's gains: {s['gains']}")

c.finish()
