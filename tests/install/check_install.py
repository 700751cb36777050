#!/usr/bin/python3
"""The installed package as a user gets it (issue: flexjoint for its users).

1. `cmake --install` into a fresh prefix: flexctl, the libraries, the headers under include/flex/,
   the CMake package with its version file, the robots, the DBC.
2. examples/joint_hold, its own CMake project, configured with find_package(flexjoint 0.2) against
   that prefix (not the source tree), built and run against the simulated arm.
3. `cpack -G DEB`, the package unpacked into a temporary root (dpkg -x), and its flexctl run from
   there: the default robot is the one under the package's share/flexjoint, not the source tree's.
Prints one JSON line of what it saw; exit 0 when every check holds.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

ap = argparse.ArgumentParser()
ap.add_argument("--build", required=True, help="the host build tree")
ap.add_argument("--source", required=True, help="the source tree")
a = ap.parse_args()
failures = []
seen = {}


def check(ok, what):
    if not ok:
        failures.append(what)
    return ok


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


with tempfile.TemporaryDirectory() as tmp:
    prefix = os.path.join(tmp, "prefix")
    r = run(["cmake", "--install", a.build, "--prefix", prefix])
    check(r.returncode == 0, "cmake --install: " + r.stderr[-500:])
    for rel in ["bin/flexctl", "include/flex/api/robot_session.hpp", "include/flex/common/version.hpp",
                "lib/cmake/flexjoint/flexjoint-config.cmake", "lib/cmake/flexjoint/flexjoint-config-version.cmake",
                "lib/cmake/flexjoint/flexjoint-targets.cmake", "share/flexjoint/robots/lwr7/robot.yaml",
                "share/flexjoint/robots/lwr7/lwr7.urdf", "share/flexjoint/flexjoint.dbc", "share/flexjoint/plot_sim.py"]:
        check(os.path.exists(os.path.join(prefix, rel)), "installed: " + rel)
    seen["libraries"] = len(glob.glob(os.path.join(prefix, "lib", "libflex_*.a")))
    check(seen["libraries"] >= 15, "the libraries installed")

    # The example against the install only: its own project, the package found by CMAKE_PREFIX_PATH.
    example = os.path.join(tmp, "joint_hold")
    r = run(["cmake", "-S", os.path.join(a.source, "examples", "joint_hold"), "-B", example, "-G", "Ninja",
             "-DCMAKE_PREFIX_PATH=" + prefix, "-DCMAKE_BUILD_TYPE=Release"])
    check(r.returncode == 0, "the example's configure: " + (r.stdout + r.stderr)[-800:])
    with open(os.path.join(example, "CMakeCache.txt")) as f:
        cache = f.read()
    seen["example_found"] = next((l.split("=", 1)[1] for l in cache.splitlines() if l.startswith("flexjoint_DIR:")), "")
    check(seen["example_found"].startswith(prefix), "the example found the installed package, not the build tree")
    r = run(["cmake", "--build", example])
    check(r.returncode == 0, "the example's build: " + (r.stdout + r.stderr)[-800:])
    # Function, not timing: a loaded machine may preempt a callback for milliseconds.
    r = run([os.path.join(example, "joint_hold"), "--duration", "1", "--budget", "0.1"])
    line = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else "{}"
    result = json.loads(line)
    seen["example"] = result
    check(r.returncode == 0 and result.get("completed") is True, "the example held the arm: " + line + r.stderr[-300:])

    # The Debian package, unpacked into a root of its own.
    out = os.path.join(tmp, "deb")
    r = run(["cpack", "-G", "DEB", "--config", os.path.join(a.build, "CPackConfig.cmake"), "-B", out])
    check(r.returncode == 0, "cpack: " + (r.stdout + r.stderr)[-800:])
    debs = glob.glob(os.path.join(out, "*.deb"))
    if check(len(debs) == 1, "one .deb"):
        seen["deb"] = os.path.basename(debs[0])
        files = run(["dpkg-deb", "-c", debs[0]]).stdout
        for rel in ["./usr/bin/flexctl", "./usr/lib/cmake/flexjoint/flexjoint-config.cmake", "./usr/include/flex/api/robot_session.hpp",
                    "./usr/share/flexjoint/robots/lwr7/robot.yaml"]:
            check(rel in files, "in the .deb: " + rel)
        root = os.path.join(tmp, "root")
        r = run(["dpkg", "-x", debs[0], root])
        check(r.returncode == 0, "dpkg -x: " + r.stderr)
        flexctl = os.path.join(root, "usr", "bin", "flexctl")
        sim = os.path.join(tmp, "sim")
        r = run([flexctl, "sim", "--scenario", "free-motion", "--transport", "direct", "--out", sim, "--no-plots"], cwd=tmp)
        check(r.returncode == 0, "the package's flexctl sim: " + r.stderr[-500:])
        if r.returncode == 0:
            with open(os.path.join(sim, "summary.json")) as f:
                config = json.load(f)["robot"]["config"]
            seen["robot_config"] = config
            check(config.startswith(os.path.join(root, "usr", "share", "flexjoint")),
                  "the package's flexctl read the package's robot, not the source tree's: " + config)

seen["failures"] = failures
print(json.dumps(seen))
sys.exit(1 if failures else 0)
