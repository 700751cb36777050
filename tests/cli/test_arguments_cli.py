#!/usr/bin/env python3
"""flexctl's argument errors, --version and model --config, as a user runs them. An argument that
is wrong is an argument error however late it is found: `replay --into joint 9` (known wrong only
once the robot is loaded) exits with the same code and message form as an option CLI11 refuses
while parsing (`scope --joint 9`), prints no JSON and runs nothing; so do the other forms of
--into, --map, --trigger, --q. --version names the build (git describe of the source tree).

    test_arguments_cli.py FLEXCTL SOURCE_DIR CMAKE"""
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

flexctl, source, cmake = sys.argv[1], sys.argv[2], sys.argv[3]
c = Checks()


def run(*args):
    return subprocess.run([flexctl, *args], capture_output=True, text=True)


# The code CLI11 gives an invalid value while parsing: the reference for every argument error.
parse_time = run("scope", "--iface", "flexnone0", "--joint", "9", "--out", os.path.join(tempfile.mkdtemp(), "s.json"))
ARGUMENT_ERROR = parse_time.returncode
c.check(ARGUMENT_ERROR not in (0, 1) and parse_time.stderr.startswith("--joint: "),
        f"scope --joint 9 is refused by CLI11 while parsing: rc {ARGUMENT_ERROR} {parse_time.stderr!r}")

log = os.path.join(tempfile.mkdtemp(), "one.log")
with open(log, "w") as f:
    f.write("(0000000000.000000) sim0 700#010002001279\n")

for args, message in ((["--into", "joint", "9"], "--into: joint 9 is not a joint of lwr7, which has joints 1 to 7"),
                      (["--into", "joint", "0"], "--into: joint 0 is not a joint of lwr7, which has joints 1 to 7"),
                      (["--into", "joint", "x"], "--into: joint takes a joint number (1, 2, ...), not 'x'"),
                      (["--into", "joint"], "--into: joint takes the joint number: --into joint N"),
                      (["--into", "node", "3"], "--into: node takes no joint number"),
                      (["--into", "nose"], "--into: takes node or joint N, not 'nose'"),
                      (["--map", "sim0"], "--map: takes FROM=TO, not 'sim0'"),
                      (["--map", "can0=vcan0"], "--map: the trace has frames logged on 'sim0': give --iface IF or --map sim0=IF")):
    r = run("replay", log, *args)
    c.check(r.returncode == ARGUMENT_ERROR and r.stderr.startswith(message) and r.stdout == "",
            f"replay {' '.join(args)}: rc {r.returncode} (argument errors: {ARGUMENT_ERROR}), stdout {r.stdout!r}, stderr {r.stderr!r}")
# A joint of the robot is no argument error: the replay runs and reports (one frame: no mismatch to name).
r = run("replay", log, "--into", "joint", "7")
c.check(r.returncode in (0, 1) and r.returncode != ARGUMENT_ERROR and json.loads(r.stdout).get("joint") == 7,
        f"replay --into joint 7 runs: rc {r.returncode} {r.stdout!r} {r.stderr!r}")
# Options that cannot go together, and a missing one: CLI11's own codes for those.
r = run("replay", log, "--into", "node", "--iface", "flexnone0")
c.check(r.returncode not in (0, 1) and "excludes" in r.stderr and r.stdout == "", f"--into with --iface: {r.returncode} {r.stderr!r}")
r = run("replay", log)
c.check(r.returncode not in (0, 1) and "is required" in r.stderr, f"replay without a target: {r.returncode} {r.stderr!r}")
r = run("scope", "--iface", "flexnone0", "--joint", "1", "--out", "x.json", "--trigger", "later")
c.check(r.returncode == ARGUMENT_ERROR and r.stderr.startswith("--trigger: "), f"scope --trigger later: {r.returncode} {r.stderr!r}")

# model: --q checked against the model's joints, an argument error too.
for q, message in (("0,1", "--q: 2 values for a model with 7 joints"), ("0,a,0,0,0,0,0", "--q: 'a' is not a finite number")):
    r = run("model", "--q", q)
    c.check(r.returncode == ARGUMENT_ERROR and r.stderr.startswith(message), f"model --q {q}: {r.returncode} {r.stderr!r}")

# model --config: the config's URDF and chain; the default robot without --urdf.
Q = "0,0.6,0,-1.4,0,1.1,0"
default = run("model", "--q", Q)
given = run("model", "--config", os.path.join(source, "config", "robots", "lwr7", "robot.yaml"), "--q", Q)
by_urdf = run("model", "--urdf", os.path.join(source, "config", "robots", "lwr7", "lwr7.urdf"), "--q", Q)
if c.check(default.returncode == 0 and given.returncode == 0 and by_urdf.returncode == 0,
           f"model with no robot, --config, --urdf: {default.stderr} {given.stderr} {by_urdf.stderr}"):
    d, g, u = json.loads(default.stdout), json.loads(given.stdout), json.loads(by_urdf.stdout)
    c.check(d == g, "model without --config is the default robot's config")
    c.check(g["n"] == 7 and g["mass_matrix"] == u["mass_matrix"] and g["joints"] == u["joints"],
            "model --config uses the URDF the config names")
iiwa = run("model", "--config", os.path.join(source, "tests", "data", "iiwa14_robot.yaml"), "--q", "0,0,0,0,0,0,0")
c.check(iiwa.returncode == 0 and json.loads(iiwa.stdout)["base"] != json.loads(default.stdout or "{}").get("base"),
        f"model --config another robot: {iiwa.stderr}")
r = run("model", "--config", "x.yaml", "--urdf", "y.urdf", "--q", Q)
c.check(r.returncode not in (0, 1) and "excludes" in r.stderr, f"--config with --urdf: {r.returncode} {r.stderr!r}")

# --version: the project's version and the build id.
r = run("--version")
m = re.fullmatch(r"flexctl (\d+\.\d+\.\d+) \(build (.+)\), CAN protocol (\d+\.\d+)\n", r.stdout)
c.check(r.returncode == 0 and m, f"--version: rc {r.returncode} {r.stdout!r}")
cmake_lists = open(os.path.join(source, "CMakeLists.txt")).read()
if m:
    c.check(re.search(r"project\(flexjoint VERSION " + re.escape(m.group(1)) + r"\b", cmake_lists), "the project's version")
    head = subprocess.run(["git", "-C", source, "rev-parse", "--short=7", "HEAD"], capture_output=True, text=True)
    if os.path.exists(os.path.join(source, ".git")) and head.returncode == 0:
        c.check(head.stdout.strip() in m.group(2), f"the build id {m.group(2)!r} names the commit {head.stdout.strip()}")
    else:
        c.check(m.group(2).startswith("unknown"), f"not a git checkout: {m.group(2)!r}")
# The id outside git, and a packager's id (cmake/FlexBuildId.cmake, as the build runs it).
script = os.path.join(source, "cmake", "FlexBuildId.cmake")
for extra, expected in (([], '"unknown (not a git checkout)"'), (["-DFLEX_BUILD_ID=debian-1.2"], '"debian-1.2"')):
    work = tempfile.mkdtemp()
    header = os.path.join(work, "id.hpp")
    r = subprocess.run([cmake, f"-DSOURCE_DIR={work}", f"-DOUTPUT={header}", *extra, "-P", script], capture_output=True, text=True)
    text = open(header).read() if os.path.exists(header) else ""
    c.check(r.returncode == 0 and f"#define FLEX_BUILD_ID {expected}" in text, f"build id {extra}: {r.stderr} {text!r}")
    before = os.stat(header).st_mtime_ns if text else 0
    subprocess.run([cmake, f"-DSOURCE_DIR={work}", f"-DOUTPUT={header}", *extra, "-P", script], capture_output=True)
    c.check(text and os.stat(header).st_mtime_ns == before, "an unchanged id leaves the header alone (nothing rebuilds)")
c.finish()
