#!/usr/bin/python3
"""The installed package as a user gets it (issue: flexjoint for its users).

1. `cmake --install` into a fresh prefix: flexctl, the libraries, the headers under include/flex/,
   the CMake package with its version file, the robots, the DBC.
2. Each example (joint_hold, model_at_pose, decode_log), its own CMake project, configured with
   find_package(flexjoint 0.2) against that prefix (not the source tree), built and run: a law
   holding the simulated arm, a URDF's M, g and J, a bus log's signals.
3. The Python module from the prefix (PYTHONPATH=PREFIX/lib/python3/dist-packages): it finds the
   prefix's robot, not the source tree's, and gives flexctl's numbers.
4. `cpack -G DEB`, the package unpacked into a temporary root (dpkg -x), and its flexctl run from
   there: the default robot is the one under the package's share/flexjoint, not the source tree's;
   its can.log decoded by decode_log.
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

    # Each example against the install only: its own project, the package found by CMAKE_PREFIX_PATH.
    built = {}
    for name in ["joint_hold", "model_at_pose", "decode_log"]:
        d = os.path.join(tmp, name)
        r = run(["cmake", "-S", os.path.join(a.source, "examples", name), "-B", d, "-G", "Ninja",
                 "-DCMAKE_PREFIX_PATH=" + prefix, "-DCMAKE_BUILD_TYPE=Release"])
        check(r.returncode == 0, name + "'s configure: " + (r.stdout + r.stderr)[-800:])
        with open(os.path.join(d, "CMakeCache.txt")) as f:
            found = next((l.split("=", 1)[1] for l in f.read().splitlines() if l.startswith("flexjoint_DIR:")), "")
        check(found.startswith(prefix), name + " found the installed package, not the build tree: " + found)
        r = run(["cmake", "--build", d])
        check(r.returncode == 0, name + "'s build: " + (r.stdout + r.stderr)[-800:])
        built[name] = os.path.join(d, name)
    seen["examples_found"] = prefix + "/lib/cmake/flexjoint"
    # Function, not timing: a loaded machine may preempt a callback for milliseconds.
    r = run([built["joint_hold"], "--duration", "1", "--budget", "0.1"])
    line = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else "{}"
    result = json.loads(line)
    seen["joint_hold"] = result
    check(r.returncode == 0 and result.get("completed") is True, "joint_hold held the arm: " + line + r.stderr[-300:])
    urdf = os.path.join(prefix, "share", "flexjoint", "robots", "lwr7", "lwr7.urdf")
    r = run([built["model_at_pose"], urdf, "0", "0.5", "0", "-1.2", "0", "0.8", "0"])
    check(r.returncode == 0, "model_at_pose: " + r.stderr)
    if r.returncode == 0:
        m = json.loads(r.stdout)
        M, g, J = m["M"], m["g"][0], m["J"]
        check(m["joints"] == 7 and len(M) == 7 and len(g) == 7 and len(J) == 6 and len(J[0]) == 7, "model_at_pose's sizes")
        check(all(abs(M[i][k] - M[k][i]) <= 1e-12 * abs(M[i][i]) for i in range(7) for k in range(7)) and
              all(M[i][i] > 0 for i in range(7)), "M symmetric with a positive diagonal")
        check(abs(g[0]) < 1e-9 and max(abs(x) for x in g) > 1.0, "g: none about the vertical first axis, some elsewhere")
        seen["model_at_pose"] = {"M_11": M[0][0], "g_2": g[1], "J_shape": [len(J), len(J[0])]}

    # The Python module from the prefix, run outside the source tree.
    site = os.path.join(prefix, "lib", "python3", "dist-packages")
    script = ("import json, flexjoint as fj; r = fj.Robot(); q = r.equilibrium_rad; "
              "print(json.dumps({'module': fj.__file__, 'config': r.config_path, 'q': list(q), 'gravity': list(r.model.gravity(q)), "
              "'version': fj.__version__}))")
    r = run(["/usr/bin/python3", "-c", script], cwd=tmp, env={**os.environ, "PYTHONPATH": site})
    if check(r.returncode == 0, "the installed Python module: " + r.stderr[-500:]):
        py = json.loads(r.stdout)
        seen["python"] = {k: py[k] for k in ("module", "config", "version")}
        check(py["module"].startswith(site) and py["config"].startswith(os.path.join(prefix, "share", "flexjoint")),
              "the installed module found the prefix's robot: " + json.dumps(py))
        q = ",".join(repr(float(v)) for v in py["q"])
        ref = json.loads(run([os.path.join(prefix, "bin", "flexctl"), "model", "--json", "--q", q], cwd=tmp).stdout)
        check(py["gravity"] == ref["gravity"], "the installed module's g equals the installed flexctl's")

    # The Debian package, unpacked into a root of its own.
    out = os.path.join(tmp, "deb")
    r = run(["cpack", "-G", "DEB", "--config", os.path.join(a.build, "CPackConfig.cmake"), "-B", out])
    check(r.returncode == 0, "cpack: " + (r.stdout + r.stderr)[-800:])
    debs = glob.glob(os.path.join(out, "*.deb"))
    if check(len(debs) == 1, "one .deb"):
        seen["deb"] = os.path.basename(debs[0])
        files = run(["dpkg-deb", "-c", debs[0]]).stdout
        for rel in ["./usr/bin/flexctl", "./usr/lib/cmake/flexjoint/flexjoint-config.cmake", "./usr/include/flex/api/robot_session.hpp",
                    "./usr/share/flexjoint/robots/lwr7/robot.yaml", "./usr/lib/python3/dist-packages/flexjoint/__init__.py"]:
            check(rel in files, "in the .deb: " + rel)
        root = os.path.join(tmp, "root")
        r = run(["dpkg", "-x", debs[0], root])
        check(r.returncode == 0, "dpkg -x: " + r.stderr)
        # The package's Python module, from the unpacked root: the package's robot.
        deb_site = os.path.join(root, "usr", "lib", "python3", "dist-packages")
        r = run(["/usr/bin/python3", "-c", "import flexjoint as fj; print(fj.Robot().config_path)"], cwd=tmp,
                env={**os.environ, "PYTHONPATH": deb_site})
        check(r.returncode == 0 and r.stdout.strip().startswith(os.path.join(root, "usr", "share", "flexjoint")),
              "the package's Python module read the package's robot: " + r.stdout + r.stderr[-300:])
        flexctl = os.path.join(root, "usr", "bin", "flexctl")
        sim = os.path.join(tmp, "sim")
        r = run([flexctl, "sim", "--scenario", "free-motion", "--out", sim, "--no-plots"], cwd=tmp)
        check(r.returncode == 0, "the package's flexctl sim: " + r.stderr[-500:])
        if r.returncode == 0:
            with open(os.path.join(sim, "summary.json")) as f:
                config = json.load(f)["robot"]["config"]
            seen["robot_config"] = config
            check(config.startswith(os.path.join(root, "usr", "share", "flexjoint")),
                  "the package's flexctl read the package's robot, not the source tree's: " + config)
            # Its bus log, decoded by the example built against the install.
            r = run([built["decode_log"], os.path.join(sim, "can.log")])
            check(r.returncode == 0, "decode_log: " + r.stderr[-300:])
            if r.returncode == 0:
                summary = json.loads(r.stderr.strip().splitlines()[-1])
                header = r.stdout.split("\n", 1)[0].split(",")
                seen["decode_log"] = summary
                check(summary["accepted"] > 1000 and summary["rejected"] == 0 and summary["unknown"] == 0,
                      "decode_log accepted every frame of the simulator's log")
                check(header[0] == "t_s" and "state_3.theta" in header and "command.u_5" in header, "decode_log's CSV columns")

seen["failures"] = failures
print(json.dumps(seen))
sys.exit(1 if failures else 0)
