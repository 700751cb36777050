#!/usr/bin/env python3
"""flexctl torque-loop as a user runs it: good input produces OUT.csv; every kind of bad input
gives a message naming the file and line, a non-zero exit, and no output file."""
import math
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

FLEXCTL = sys.argv[1]
JOINT = """joint:
  rate_hz: 3000
  motor_inertia_kgm2: 0.5                  # B
  desired_motor_inertia_kgm2: 0.1          # B_theta
  stiffness_Nm_per_rad: 10000              # K
  damping_Nms_per_rad: 20                  # D
  torque_derivative_gain_Nms_per_rad: 10   # K_s
  tau_dot_cutoff_hz: 300
  motor_torque_limit_Nm: 500
"""
c = Checks()


def run(workdir, params_text, input_text, extra=()):
    params = os.path.join(workdir, "JOINT.yaml")
    inp = os.path.join(workdir, "IN.csv")
    out = os.path.join(workdir, "OUT.csv")
    with open(params, "w") as f:
        f.write(params_text)
    with open(inp, "w") as f:
        f.write(input_text)
    args = [FLEXCTL, "torque-loop", "--params", params, "--input", inp, "--output", out, *extra]
    result = subprocess.run(args, capture_output=True, text=True)
    return result, out


def sine_csv(n=600, rate=3000.0, freq=60.0):
    rows = ["t_s,tau_Nm,theta_rad,u_Nm"]
    for k in range(n):
        t = k / rate
        tau = 10.0 * math.sin(2 * math.pi * freq * t)
        rows.append(f"{t:.9f},{tau:.9f},{tau / 10000:.9f},{tau:.9f}")
    return "\n".join(rows) + "\n"


with tempfile.TemporaryDirectory() as work:
    # Good input.
    result, out = run(work, JOINT, sine_csv())
    c.check(result.returncode == 0, f"good input exits 0 (stderr: {result.stderr})")
    with open(out) as f:
        lines = f.read().splitlines()
    c.check(lines[0] == "t_s,tau_dot_Nm_per_s,tau_m_Nm", "output header")
    c.check(len(lines) == 601, f"one output row per input row ({len(lines) - 1})")
    values = [list(map(float, line.split(","))) for line in lines[1:]]
    # Every number reads back to the bits the loop computed: t_s as given, tau' a whole number
    # of Q17.14 steps, tau_m of Q10.21 steps (a 9-digit print would lose their last bits).
    inputs = [float(line.split(",")[0]) for line in sine_csv().splitlines()[1:]]
    c.check([v[0] for v in values] == inputs, "t_s reads back as the input's")
    inexact = [line for line, v in zip(lines[1:], values) if (v[1] * 2 ** 14) % 1 != 0 or (v[2] * 2 ** 21) % 1 != 0]
    c.check(not inexact, f"tau' and tau_m read back to whole fixed-point steps: {inexact[:3]}")
    long_mantissas = sum(1 for v in values if len(repr(v[2]).replace("-", "").replace(".", "").lstrip("0")) > 9)
    c.check(long_mantissas > 0, "the output has values that need more than 9 significant digits (the check above is not vacuous)")
    peak = max(abs(v[1]) for v in values[200:])
    ideal = 10 * 2 * math.pi * 60 / math.sqrt(1 + (60 / 300) ** 2)
    c.check(abs(peak / ideal - 1) < 0.01, f"tau' peak {peak} against ideal {ideal}")
    c.check(values[0][1] == 0.0, "first tick has tau' = 0")
    # u = tau: tau_m = tau + c tau' with c = -3 ms.
    c.check(all(abs(v[2] - (10 * math.sin(2 * math.pi * 60 * v[0]) - 0.003 * v[1])) < 1e-5 for v in values),
          "tau_m = tau + c tau' when u = tau")

    def expect_error(name, params_text, input_text, fragment):
        with tempfile.TemporaryDirectory() as d:
            result, out = run(d, params_text, input_text)
            c.check(result.returncode != 0, f"{name}: non-zero exit")
            c.check(fragment in result.stderr, f"{name}: message contains {fragment!r}: {result.stderr!r}")
            c.check(not os.path.exists(out), f"{name}: no output file")
            leftovers = [p for p in os.listdir(d) if p not in ("JOINT.yaml", "IN.csv")]
            c.check(not leftovers, f"{name}: nothing left behind ({leftovers})")

    good = sine_csv(10)
    expect_error("missing key", JOINT.replace("  rate_hz: 3000\n", ""), good,
                 "JOINT.yaml:2: missing key 'joint.rate_hz'")
    expect_error("unknown key", JOINT + "  gain: 3\n", good, "JOINT.yaml:10: unknown key 'joint.gain'")
    expect_error("invalid value", JOINT.replace("0.1 ", "0 "), good,
                 "JOINT.yaml:4: 'joint.desired_motor_inertia_kgm2': desired motor inertia B_theta must be > 0")
    expect_error("cut-off above Nyquist", JOINT.replace("cutoff_hz: 300", "cutoff_hz: 1600"), good,
                 "JOINT.yaml:8: 'joint.tau_dot_cutoff_hz'")
    expect_error("bad header", JOINT, good.replace("u_Nm", "u"), "IN.csv:1: header is")
    bad_number = good.splitlines()
    bad_number[3] = "0.001,abc,0,0"
    expect_error("not a number", JOINT, "\n".join(bad_number) + "\n", "IN.csv:4: column 'tau_Nm': 'abc' is not a number")
    bad_number[3] = "0.001,nan,0,0"
    expect_error("NaN", JOINT, "\n".join(bad_number) + "\n", "IN.csv:4: column 'tau_Nm': 'nan' is not finite")
    bad_number[3] = "0.001,0,0,inf"
    expect_error("inf", JOINT, "\n".join(bad_number) + "\n", "IN.csv:4: column 'u_Nm': 'inf' is not finite")
    bad_number[3] = "0.0,0,0,0"
    expect_error("time not increasing", JOINT, "\n".join(bad_number) + "\n", "IN.csv:4: t_s 0 does not increase")
    bad_number[3] = "0.001,2000,0,0"
    expect_error("torque out of range", JOINT, "\n".join(bad_number) + "\n", "IN.csv:4: column 'tau_Nm'")
    bad_number[3] = "0.001,1,0"
    expect_error("short row", JOINT, "\n".join(bad_number) + "\n", "IN.csv:4: expected 4 fields, found 3")
    expect_error("empty input", JOINT, "", "IN.csv:1: empty file")

    # An existing output file survives a failed run unchanged.
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "OUT.csv")
        with open(out, "w") as f:
            f.write("previous\n")
        result, _ = run(d, JOINT, "t_s,tau_Nm,theta_rad,u_Nm\n0,x,0,0\n")
        c.check(result.returncode != 0, "failed run over an existing output: non-zero exit")
        c.check(open(out).read() == "previous\n", "existing output untouched by a failed run")

    # A missing option is a usage error.
    result = subprocess.run([FLEXCTL, "torque-loop", "--params", "x.yaml"], capture_output=True, text=True)
    c.check(result.returncode != 0 and "--input" in result.stderr, f"missing --input is reported: {result.stderr!r}")
    result = subprocess.run([FLEXCTL, "torque-loop", "--params", "/nonexistent.yaml", "--input", "a", "--output", "b"],
                            capture_output=True, text=True)
    c.check(result.returncode != 0 and "/nonexistent.yaml: cannot open" in result.stderr, "missing params file")

    # A fuzz finding as a user meets it: a YAML complex key (yaml-cpp's TypedBadConversion once
    # escaped as "yaml-cpp: error at line 9, column 4: bad conversion") names the file and line.
    complex_key = os.path.join(sys.argv[2], "fuzz", "regressions", "config_yaml", "complex-key.yaml")
    with tempfile.TemporaryDirectory() as d:
        inp, out = os.path.join(d, "IN.csv"), os.path.join(d, "OUT.csv")
        with open(inp, "w") as f:
            f.write(sine_csv(10))
        result = subprocess.run([FLEXCTL, "torque-loop", "--params", complex_key, "--input", inp, "--output", out],
                                capture_output=True, text=True)
        c.check(result.returncode == 1 and f"{complex_key}:9: a key at the top level is not a plain name" in result.stderr
                and "yaml-cpp" not in result.stderr, f"complex key: rc {result.returncode}, {result.stderr!r}")
        c.check(not os.path.exists(out), "complex key: no output file")

c.finish()
