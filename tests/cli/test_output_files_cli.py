#!/usr/bin/env python3
"""flexctl's output files as a user meets them (issue 19): the mode the umask gives; --out on a
non-empty folder refused, --force removing only what a previous run wrote; an output that is an
input refused before anything is written; the plot script run without a shell (any character in a
folder name), its failure an error; the simulator's CAN log in candump -L's timestamp format."""
import json
import os
import re
import shutil
import stat
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "support"))
from checks import Checks  # noqa: E402

flexctl = os.path.abspath(sys.argv[1])
c = Checks()
work = tempfile.mkdtemp(prefix="flex_output_files_")


def run(args, umask=None, env=None, cwd=None):
    preexec = (lambda: os.umask(umask)) if umask is not None else None
    return subprocess.run([flexctl] + args, capture_output=True, text=True, preexec_fn=preexec, env=env, cwd=cwd)


def mode_of(path):
    return stat.S_IMODE(os.stat(path).st_mode)


def content(path):
    with open(path, "rb") as fh:
        return fh.read()


def write(path, text):
    with open(path, "w") as fh:
        fh.write(text)


JOINT_YAML = """joint:
  rate_hz: 3000
  motor_inertia_kgm2: 0.5
  desired_motor_inertia_kgm2: 0.1
  stiffness_Nm_per_rad: 10000
  damping_Nms_per_rad: 20
  torque_derivative_gain_Nms_per_rad: 10
  tau_dot_cutoff_hz: 300
  motor_torque_limit_Nm: 500
"""
params = os.path.join(work, "joint.yaml")
samples = os.path.join(work, "in.csv")
write(params, JOINT_YAML)
write(samples, "t_s,tau_Nm,theta_rad,u_Nm\n" + "".join(f"{k / 3000!r},{0.1 * k!r},0,1\n" for k in range(30)))

# 1. Every output file gets 0666 & ~umask: sim's trace, summary, CAN log and plots, torque-loop's
# and decode's CSVs. The 077 run goes into an existing empty folder (accepted).
runs = {}
for mask in (0o022, 0o077):
    out = os.path.join(work, f"umask{mask:03o}")
    if mask == 0o077:
        os.mkdir(out)
    r = run(["sim", "--scenario", "joint-silent", "--out", out], umask=mask)
    runs[mask] = out
    if not c.check(r.returncode == 0, f"sim under umask {mask:03o}: rc {r.returncode}, {r.stderr}"):
        continue
    names = sorted(os.listdir(out))
    c.check({"trace.csv", "summary.json", "can.log", "overview.png"} <= set(names), f"sim wrote {names}")
    for name in names:
        got = mode_of(os.path.join(out, name))
        c.check(got == 0o666 & ~mask, f"umask {mask:03o}: {name} is {got:03o}, expected {0o666 & ~mask:03o}")
    loop_out = os.path.join(work, f"torque_{mask:03o}.csv")
    r = run(["torque-loop", "--params", params, "--input", samples, "--output", loop_out], umask=mask)
    c.check(r.returncode == 0 and mode_of(loop_out) == 0o666 & ~mask,
            f"torque-loop output under umask {mask:03o}: rc {r.returncode}, {r.stderr}")
    decoded = os.path.join(work, f"decode_{mask:03o}.csv")
    r = run(["decode", os.path.join(out, "can.log"), "--csv", decoded], umask=mask)
    c.check(r.returncode == 0 and mode_of(decoded) == 0o666 & ~mask,
            f"decode CSV under umask {mask:03o}: rc {r.returncode}, {r.stderr}")

# 2. The simulator's CAN log: candump -L's "(%010lu.%06lu)", exactly 6 decimals on every line; it
# still replays bit-exactly where it did (joint-silent, into the node and into joint 3).
log = os.path.join(runs[0o022], "can.log")
if c.check(os.path.exists(log), "joint-silent wrote can.log"):
    lines = open(log).read().splitlines()
    stamp = re.compile(r"^\(\d{10}\.\d{6}\) sim0 [0-9A-F]{3}##?[0-9A-F]*$")
    bad = [line for line in lines if not stamp.match(line)]
    c.check(len(lines) > 1000 and not bad, f"{len(lines)} lines, not candump -L's timestamp format: {bad[:3]}")
    c.check(any(not line.startswith("(0000000000.000000)") for line in lines), "times past the start-up")
    for into in (["node"], ["joint", "3"]):
        r = run(["replay", log, "--into"] + into)
        result = json.loads(r.stdout) if r.stdout else {}
        c.check(r.returncode == 0 and result.get("bit_exact") is True,
                f"replay --into {' '.join(into)}: rc {r.returncode}, {r.stdout} {r.stderr}")

# 3. --out on a non-empty folder: refused, nothing touched; --force removes only a previous run's
# files (stale logs and plots included) and says which, and leaves everything else.
folder = runs[0o022]
before = {name: content(os.path.join(folder, name)) for name in os.listdir(folder)}
r = run(["sim", "--scenario", "node-silent", "--out", folder, "--no-plots"])
c.check(r.returncode == 1 and r.stderr.startswith(
    f"flexctl: error: --out {folder} is not empty (can.log, node_inputs.json, overview.png, summary.json, trace.csv): give a new or empty "
    "folder, or --force to remove what a previous flexctl sim wrote there"), f"non-empty --out refused: {r.stderr!r}")
# --force only where a previous run left its summary: someone else's can.log and trace.csv stay.
foreign = os.path.join(work, "foreign")
os.mkdir(foreign)
write(os.path.join(foreign, "can.log"), "(0000000000.000000) vcan0 123#00\n")
write(os.path.join(foreign, "trace.csv"), "mine\n")
r = run(["sim", "--scenario", "node-silent", "--out", foreign, "--no-plots", "--force"])
c.check(r.returncode == 1 and "holds no summary.json of a flexctl sim run" in r.stderr and
        sorted(os.listdir(foreign)) == ["can.log", "trace.csv"], f"--force on a folder of no run: {r.returncode} {r.stderr!r}")
c.check({name: content(os.path.join(folder, name)) for name in os.listdir(folder)} == before, "the refused run touched nothing")
write(os.path.join(folder, "notes.txt"), "mine\n")
write(os.path.join(folder, "can_7.log"), "stale\n")
write(os.path.join(folder, "impact_z.png"), "stale\n")
write(os.path.join(folder, "summary.json.tmp-Zz09aB"), "a killed run's temporary\n")
os.mkdir(os.path.join(folder, "keep"))
r = run(["sim", "--scenario", "node-silent", "--out", folder, "--no-plots", "--force"])
c.check(r.returncode == 0, f"--force: rc {r.returncode}, {r.stderr}")
c.check(f"flexctl sim: --force: removed from {folder}: can.log, can_7.log, impact_z.png, node_inputs.json, overview.png, "
        "summary.json, summary.json.tmp-Zz09aB, trace.csv; left alone (not written by flexctl sim): keep, notes.txt" in r.stderr,
        f"--force says what it removed: {r.stderr!r}")
c.check(sorted(os.listdir(folder)) == ["can.log", "keep", "node_inputs.json", "notes.txt", "summary.json", "trace.csv"],
        f"after --force: {sorted(os.listdir(folder))}")
c.check(content(os.path.join(folder, "notes.txt")) == b"mine\n", "a file of the user's is left as it was")
c.check(json.load(open(os.path.join(folder, "summary.json")))["scenario"] == "node-silent", "the new run's summary")
r = run(["sim", "--scenario", "joint-silent", "--out", params, "--no-plots"])
c.check(r.returncode == 1 and f"--out {params} exists and is not a folder" in r.stderr, f"--out a file: {r.stderr!r}")
# A scenario of several runs writes runs/NAME/; --force clears each run's folder, and keeps what
# the user put there (and the folders that hold it).
multi = os.path.join(work, "multi")
r = run(["sim", "--scenario", "damping-modes", "--out", multi, "--no-plots"])
c.check(r.returncode == 0, f"damping-modes: rc {r.returncode}, {r.stderr}")
runs_dir = os.path.join(multi, "runs")
c.check(sorted(os.listdir(multi)) == ["runs", "summary.json"], f"a multi-run folder: {sorted(os.listdir(multi))}")
c.check(len(os.listdir(runs_dir)) == 12 and sorted(os.listdir(os.path.join(runs_dir, "xi0.7-mode1"))) ==
        ["can.log", "node_inputs.json", "trace.csv"], f"runs/NAME/: {sorted(os.listdir(runs_dir))}")
write(os.path.join(runs_dir, "xi0.7-mode1", "mine.txt"), "mine\n")
r = run(["sim", "--scenario", "joint-silent", "--out", multi, "--no-plots", "--force"])
c.check(r.returncode == 0 and "left alone (not written by flexctl sim): runs/xi0.7-mode1/mine.txt" in r.stderr
        and "runs/xi1.0-mode6/trace.csv" in r.stderr, f"--force in a multi-run folder: {r.stderr!r}")
c.check(sorted(os.listdir(runs_dir)) == ["xi0.7-mode1"] and os.listdir(os.path.join(runs_dir, "xi0.7-mode1")) == ["mine.txt"],
        f"after --force only the user's file is left of runs/: {os.listdir(runs_dir)}")

# 4. An output that is an input, by any path: refused before anything is written.
os.symlink(samples, os.path.join(work, "link.csv"))
original = content(samples)
for output, option, given in (("in.csv", "--input", "in.csv"), ("./in.csv", "--input", "in.csv"), ("link.csv", "--input", "in.csv"),
                              ("joint.yaml", "--params", "joint.yaml")):
    r = run(["torque-loop", "--params", "joint.yaml", "--input", "in.csv", "--output", output], cwd=work)
    c.check(r.returncode == 1 and r.stderr == f"flexctl: error: --output {output} is the same file as {option} {given}: refused, "
            "writing it would replace the input; choose another --output\n", f"torque-loop --output {output}: {r.stderr!r}")
c.check(content(samples) == original and content(params) == JOINT_YAML.encode(), "the inputs are intact")
c.check(not [n for n in os.listdir(work) if ".tmp-" in n], "no temporary left behind")
if os.path.exists(log):
    logged = content(log)
    r = run(["decode", log, "--csv", log])
    c.check(r.returncode == 1 and f"--csv {log} is the same file as the trace {log}: refused" in r.stderr, f"decode --csv: {r.stderr!r}")
    c.check(content(log) == logged, "the trace is intact")

# 5. The plot script gets the folder as an argument, no shell: an apostrophe, a space, a $ and a ;
# are characters of the name, and a name built to break out of quotes runs nothing.
for name in ("bob's run $HOME; x", "a'; touch injected; echo 'b"):
    out = os.path.join(work, name)
    r = run(["sim", "--scenario", "joint-silent", "--out", out], cwd=work)
    c.check(r.returncode == 0 and os.path.exists(os.path.join(out, "overview.png")), f"plots in {name!r}: rc {r.returncode}, {r.stderr}")
c.check(not os.path.exists(os.path.join(work, "injected")), "nothing ran from a folder name")

# 6. A failing plot script is an error with its exit status (a matplotlib that cannot be imported).
fake = os.path.join(work, "no_matplotlib", "matplotlib")
os.makedirs(fake)
write(os.path.join(fake, "__init__.py"), "raise ImportError('matplotlib taken away by the test')\n")
env = dict(os.environ, PYTHONPATH=os.path.dirname(fake))
out = os.path.join(work, "no_plots")
r = run(["sim", "--scenario", "joint-silent", "--out", out], env=env)
c.check(r.returncode == 1 and "matplotlib taken away by the test" in r.stderr and " exited with status 1 " in r.stderr and
        "flexctl sim: error: the plots were not written" in r.stderr, f"plot failure: rc {r.returncode}, {r.stderr!r}")
c.check(os.path.exists(os.path.join(out, "summary.json")), "trace and summary written before the plots")

# 7. joint-silent's detection_cycles never wraps around (it was 1.8e19 where a classic bus stopped
# the node before the joint fell silent): a whole number of cycles, negative if before.
config_dir = os.path.normpath(os.path.join(HERE, "..", "..", "config", "robots", "lwr7"))
classic = os.path.join(work, "classic.yaml")
text = open(os.path.join(config_dir, "robot.yaml")).read()
write(classic, text.replace("urdf: lwr7.urdf", "urdf: " + os.path.join(config_dir, "lwr7.urdf"), 1) + "bus:\n  format: classic\n")
out = os.path.join(work, "classic")
r = run(["sim", "--scenario", "joint-silent", "--config", classic, "--out", out, "--no-plots"])
if r.returncode == 0:
    s = json.load(open(os.path.join(out, "summary.json")))
    d = s["detection_cycles"]
    c.check(isinstance(d, int) and abs(d) <= s["loop"]["cycles"], f"classic joint-silent: detection_cycles {d}")
else:  # a config whose bus cannot carry a cycle may be refused instead: then for its bus load
    c.check("bus" in r.stderr, f"classic joint-silent refused for another reason: {r.stderr!r}")

# An input that --force would remove (a config saved under a name the run writes): refused first.
holder = os.path.join(work, "holder")
os.mkdir(holder)
inside = os.path.join(holder, "summary.json")
write(inside, text.replace("urdf: lwr7.urdf", "urdf: " + os.path.join(config_dir, "lwr7.urdf"), 1))
r = run(["sim", "--scenario", "joint-silent", "--config", inside, "--out", holder, "--no-plots", "--force"])
c.check(r.returncode == 1 and f"the config {inside} lies in --out {holder} under a name flexctl sim writes: refused" in r.stderr,
        f"an input in --out: {r.stderr!r}")
c.check(os.listdir(holder) == ["summary.json"] and content(inside).decode() == text.replace(
    "urdf: lwr7.urdf", "urdf: " + os.path.join(config_dir, "lwr7.urdf"), 1), "the input is intact")

if c.ok():
    shutil.rmtree(work)  # kept for a look when something failed
c.finish()
