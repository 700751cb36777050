#!/usr/bin/env python3
"""flexctl design's text for a reader: numbers with at most 6 significant digits, no rounding noise
(an entry of 1e-13 beside thousands is 0, a damping ratio of 0.9999999999999806 is 1), and the
delays of the simulated loop as the loop has them (1.5 ms on x~, about 1.8 ms on x'), whether the
damping design corrects for them or not; the JSON keeps every value at full precision.

    test_design_text_cli.py FLEXCTL"""
import json
import math
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

flexctl = sys.argv[1]
c = Checks()


def run(*args):
    return subprocess.run([flexctl, "design", *args], capture_output=True, text=True)


NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def significant(token):
    mantissa = token.lstrip("-").split("e")[0].replace(".", "").lstrip("0")
    return len(mantissa)


plain = None
text, as_json = run(), run("--json")
if c.check(text.returncode == 0 and as_json.returncode == 0, f"design: {text.stderr} {as_json.stderr}"):
    tokens = [t for line in text.stdout.splitlines() for t in NUMBER.findall(line)]
    c.check(len(tokens) > 250, f"the text has its numbers: {len(tokens)}")
    long = [t for t in tokens if significant(t) > 6]
    c.check(not long, f"no number with more than 6 significant digits: {long[:10]}")
    tiny = [t for t in tokens if float(t) != 0 and abs(float(t)) < 1e-9]
    c.check(not tiny, f"no rounding noise printed: {tiny[:10]}")
    c.check("damping ratios of the linearized loop (29): [1, 1, 1, 1, 1, 1]" in text.stdout, "damping ratios 1, not 0.99999999999998")
    r = json.loads(as_json.stdout)
    # The JSON keeps full precision: the noise and the unrounded ratios are still there.
    kx = [v for row in r["cartesian_stiffness_Kx"] for v in row]
    c.check(any(v != 0 and abs(v) < 1e-9 for v in kx), "the JSON keeps K_x as computed (its rounding noise included)")
    ratios = [v for d in r["designs"].values() for v in d["damping_ratios"]]
    c.check(any(v != 1.0 and abs(v - 1.0) < 1e-9 for v in ratios), f"the JSON keeps the ratios as computed: {ratios}")
    # The matrices' real small entries stay (relative to the matrix, not absolute).
    c.check("-3.60955e-05" in text.stdout, "a small but real entry of Lambda is kept")
    a = r["applied_in_loop"]
    c.check(math.isclose(a["position_delay_s"], 1.5e-3, rel_tol=1e-12), f"position delay {a['position_delay_s']}")
    c.check(1.7e-3 < a["velocity_delay_s"] < 1.9e-3, f"velocity delay {a['velocity_delay_s']}")
    c.check(a["corrected_for_delays"] is False and a["damping_loop_correction"] == "none", "the default config does not correct")
    line = next((ln for ln in text.stdout.splitlines() if ln.startswith("in the simulated loop")), "")
    c.check("1.5 ms late on x~, 1.79682 ms on x'" in line and "not corrected" in line, f"the loop's delays in the text: {line!r}")
    c.check(" 0 s " not in text.stdout, "no 'delays 0 s'")
    plain = a["damping_Dx"]

corrected = run("--set", "controller.damping_loop_correction=delay", "--json")
corrected_text = run("--set", "controller.damping_loop_correction=delay")
if c.check(corrected.returncode == 0 and corrected_text.returncode == 0, f"design with the delay correction: {corrected.stderr}"):
    a = json.loads(corrected.stdout)["applied_in_loop"]
    c.check(a["corrected_for_delays"] is True and math.isclose(a["position_delay_s"], 1.5e-3, rel_tol=1e-12),
            f"corrected, the same delays: {a}")
    c.check(text.returncode == 0 and a["damping_Dx"] != plain, "the corrected D_x differs from (35) as designed")
    line = next((ln for ln in corrected_text.stdout.splitlines() if ln.startswith("in the simulated loop")), "")
    c.check("1.5 ms late on x~" in line and "corrected for these delays" in line, f"corrected, in the text: {line!r}")
c.finish()
