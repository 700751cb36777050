#!/usr/bin/env python3
"""tools/run, with stand-ins for dpkg-query, apt-get, sudo, cmake and ctest on PATH (nothing is
installed or built): `demo` installs only what the demo needs (no QEMU, User-Mode Linux, clang,
ARM toolchain or test packages) and builds flexctl alone, configured without the tests; `test`
installs everything, configures the tests back in and runs every tier; each step says what it
installs and builds while it does (one line per step, the build's progress by quarters); a failed
build shows the end of its output.

    test_tools_run.py SOURCE_DIR"""
import os
import shutil
import stat
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

source = sys.argv[1]
c = Checks()

STUBS = {
    # dpkg-query -W -f=... PACKAGE: installed if listed in $STUB_INSTALLED (a file).
    "dpkg-query": """#!/bin/sh
for p; do :; done
grep -qx "$p" "$STUB_INSTALLED" 2>/dev/null && printf 'install ok installed' && exit 0
exit 1
""",
    "apt-get": """#!/bin/sh
echo "apt-get $*" >> "$STUB_CALLS"
""",
    "sudo": """#!/bin/sh
exec "$@"
""",
    # cmake --preset P [-D...]: writes build/P/CMakeCache.txt; cmake --build: ninja-like lines.
    "cmake": """#!/bin/sh
echo "cmake $*" >> "$STUB_CALLS"
if [ "$1" = --preset ]; then
  mkdir -p "build/$2"
  case "$*" in *-DFLEX_BUILD_TESTS=OFF*) t=OFF ;; *) t=ON ;; esac
  case "$*" in *-DFLEX_PYTHON=OFF*) p=OFF ;; *) p=ON ;; esac
  printf 'FLEX_BUILD_TESTS:BOOL=%s\nFLEX_PYTHON:BOOL=%s\n' "$t" "$p" > "build/$2/CMakeCache.txt"
  exit 0
fi
if [ -n "${STUB_FAIL_BUILD:-}" ]; then
  echo "[1/20] Building CXX object a.o"
  echo "stub.cpp:1:1: error: the stand-in build failed"
  exit 1
fi
for k in $(seq 1 20); do echo "[$k/20] Building CXX object step$k.o"; done
""",
    "ctest": """#!/bin/sh
echo "ctest $*" >> "$STUB_CALLS"
""",
}
DEMO_STUB = """import sys
with open(sys.argv[0] + ".called", "a") as f:
    f.write(" ".join(sys.argv[1:]) + "\\n")
"""

root = tempfile.mkdtemp()
os.makedirs(os.path.join(root, "tools", "demo"))
shutil.copy(os.path.join(source, "tools", "run"), os.path.join(root, "tools", "run"))
for name in ("sim_demo.py", "torque_loop_demo.py"):
    with open(os.path.join(root, "tools", "demo", name), "w") as f:
        f.write(DEMO_STUB)
bin_dir = os.path.join(root, "stub-bin")
os.makedirs(bin_dir)
for name, text in STUBS.items():
    path = os.path.join(bin_dir, name)
    with open(path, "w") as f:
        f.write(text)
    os.chmod(path, os.stat(path).st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
calls, installed = os.path.join(root, "calls.txt"), os.path.join(root, "installed.txt")


def run(job, **env):
    open(calls, "w").close()
    e = {**os.environ, "PATH": bin_dir + os.pathsep + os.environ["PATH"], "STUB_CALLS": calls, "STUB_INSTALLED": installed, **env}
    r = subprocess.run(["bash", os.path.join(root, "tools", "run"), job], capture_output=True, text=True, cwd=root, env=e)
    return r, open(calls).read().splitlines()


def installs(lines):
    pkgs = []
    for line in lines:
        if line.startswith("apt-get ") and " install " in line:
            pkgs += [w for w in line.split()[1:] if not w.startswith("-") and w != "install"]
    return set(pkgs)


DEMO_NEEDS = {"cmake", "ninja-build", "g++", "libeigen3-dev", "libyaml-cpp-dev", "libcli11-dev", "nlohmann-json3-dev",
              "liburdfdom-dev", "libtinyxml2-dev", "python3", "python3-numpy", "python3-matplotlib"}
NOT_FOR_DEMO = {"qemu-system-arm", "user-mode-linux", "clang-14", "libfuzzer-14-dev", "gcc-arm-none-eabi", "libnewlib-arm-none-eabi",
                "binutils-arm-none-eabi", "openocd", "catch2", "liborocos-kdl-dev", "libkdl-parser-dev", "can-utils", "python3-can", "pybind11-dev", "python3-dev", "python3-pytest"}

# --- demo on a fresh machine: nothing installed, no build folder ---
r, lines = run("demo")
c.check(r.returncode == 0, f"tools/run demo: rc {r.returncode}: {r.stderr}")
got = installs(lines)
c.check(DEMO_NEEDS <= got, f"demo installs what it needs: missing {sorted(DEMO_NEEDS - got)}")
c.check(not (got & NOT_FOR_DEMO), f"demo installs nothing it does not use: {sorted(got & NOT_FOR_DEMO)}")
configures = [ln for ln in lines if ln.startswith("cmake --preset")]
c.check(configures == ["cmake --preset host -DFLEX_BUILD_TESTS=OFF -DFLEX_PYTHON=OFF"],
        f"demo configures host without the tests and the Python module: {configures}")
builds = [ln for ln in lines if ln.startswith("cmake --build")]
c.check(len(builds) == 1 and "--preset host" in builds[0] and "--target flexctl" in builds[0], f"demo builds flexctl only: {builds}")
c.check(not any(ln.startswith("ctest") for ln in lines), "demo runs no tests")
for name in ("sim_demo.py", "torque_loop_demo.py"):
    called = os.path.join(root, "tools", "demo", name + ".called")
    c.check(os.path.exists(called) and "--flexctl build/host/tools/flexctl" in open(called).read(), f"demo runs {name}")
err = r.stderr.splitlines()
c.check(all(ln.startswith("tools/run:") for ln in err) and len(err) >= 8, f"every line on stderr is a tools/run step: {err}")
for expected in ("tools/run: updating the package lists", "tools/run: installing 13 of the 13 Debian packages the demo needs",
                 "tools/run: installed in ", "tools/run: configuring build/host (cmake --preset host -DFLEX_BUILD_TESTS=OFF -DFLEX_PYTHON=OFF)",
                 "tools/run: building build/host: flexctl", "tools/run:   build/host: 25 % (5 of 20 steps)",
                 "tools/run:   build/host: 100 % (20 of 20 steps)", "tools/run: built build/host in ",
                 "tools/run: demo: the paper's experiments", "tools/run: demo: the joint board's torque loop"):
    c.check(any(ln.startswith(expected) for ln in err), f"a step line '{expected}...': {err}")
c.check(sum("% (" in ln for ln in err) == 4, f"the build's progress once per quarter: {[ln for ln in err if '% (' in ln]}")
c.check(os.path.exists(os.path.join(root, "build", "host", "tools-run-build.log")), "the build's output is kept")
c.check(err.index(next(ln for ln in err if ln.startswith("tools/run: installing"))) <
        err.index(next(ln for ln in err if ln.startswith("tools/run: building"))), "installing is said before building")

# --- test after the demo: everything installed, the tests configured back in, every tier run ---
r, lines = run("test")
c.check(r.returncode == 0, f"tools/run test: rc {r.returncode}: {r.stderr}")
got = installs(lines)
c.check(NOT_FOR_DEMO | DEMO_NEEDS <= got, f"test installs everything: missing {sorted((NOT_FOR_DEMO | DEMO_NEEDS) - got)}")
configures = [ln for ln in lines if ln.startswith("cmake --preset")]
c.check(configures == ["cmake --preset host", "cmake --preset m4", "cmake --preset g474", "cmake --preset asan"],
        f"test configures host with its tests again, m4, g474 and asan: {configures}")
c.check([ln.split("--preset ")[1].split()[0] for ln in lines if ln.startswith("cmake --build")] == ["host", "m4", "g474", "asan"],
        "test builds host, m4, g474 and asan")
c.check(not any("--target" in ln for ln in lines if ln.startswith("cmake --build")), "test builds every target")
tiers = [ln for ln in lines if ln.startswith("ctest")]
c.check(len(tiers) == 3 and all("^(unit|sim|firmware|socketcan|install|python)$" in ln for ln in tiers), f"test runs every tier: {tiers}")

# --- everything installed: no apt-get, and it says so ---
with open(installed, "w") as f:
    f.write("\n".join(sorted(NOT_FOR_DEMO | DEMO_NEEDS | got)) + "\n")
r, lines = run("demo")
c.check(r.returncode == 0 and not installs(lines) and not any(ln.startswith("apt-get") for ln in lines),
        f"nothing to install: no apt-get: {lines}")
c.check("tools/run: Debian packages for the demo: all 13 installed" in r.stderr.splitlines(), f"says all are installed: {r.stderr}")
c.check(not any(ln.startswith("cmake --preset") for ln in lines), "an existing build folder is not configured again by the demo")

# --- a failed build: non-zero, and the end of its output shown ---
r, lines = run("demo", STUB_FAIL_BUILD="1")
c.check(r.returncode != 0, "a failed build fails tools/run")
c.check("the build of build/host failed" in r.stderr and "error: the stand-in build failed" in r.stderr,
        f"the failure and the compiler's message are shown: {r.stderr}")
c.check(not os.path.exists(os.path.join(root, "tools", "demo", "sim_demo.py.called")) or
        open(os.path.join(root, "tools", "demo", "sim_demo.py.called")).read().count("\n") == 2,
        "the demo does not run after a failed build")
c.finish()
