#!/usr/bin/env python3
"""Every ctest entry of a Catch2 executable runs exactly one of its test cases.

catch_discover_tests (Catch2 2.13) splits a test name at ';' into two ctest entries that match
nothing; without `-w NoTests` Catch then prints "No test cases matched" and passes. This check
compares, per executable, the test cases the executable lists with the ctest entries that run it,
and rejects a name holding a ';'. It fails when it is given no executable or finds no entry.

  check_registration.py --list catch_tests.txt --ctest CTEST --build BUILD_DIR
  catch_tests.txt: one NAME=PATH a line (tests/CMakeLists.txt writes it)
"""
import argparse
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402


def test_cases(path):
    # The exit code is the number of test cases listed (Catch2 2.13), not a failure.
    out = subprocess.run([path, "--list-test-names-only"], capture_output=True, text=True).stdout
    return [line for line in out.splitlines() if line.strip()]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--list", required=True)
    ap.add_argument("--ctest", required=True)
    ap.add_argument("--build", required=True)
    a = ap.parse_args()
    executables = {}
    for line in open(a.list):
        line = line.strip()
        if line:
            name, path = line.split("=", 1)
            executables[name] = path
    shown = subprocess.run([a.ctest, "--test-dir", a.build, "--show-only=json-v1"], capture_output=True, text=True, check=True)
    entries = json.loads(shown.stdout)["tests"]
    c = Checks()
    c.check(executables, "Catch2 executables listed in " + a.list)
    for name, path in sorted(executables.items()):
        if not c.check(os.access(path, os.X_OK), f"{name}: built ({path})"):
            continue
        cases = test_cases(path)
        prefix = name + ":"  # TEST_PREFIX "NAME: " reaches ctest without its trailing space
        registered = [e["name"][len(prefix):] for e in entries if e.get("command", [""])[0] == path]
        bad = [t for t in cases if ";" in t]
        c.check(not bad, f"{name}: no test case name holds ';' (ctest would split it): {bad}")
        c.check(cases, f"{name}: lists test cases")
        missing = sorted(set(cases) - set(registered))
        extra = sorted(set(registered) - set(cases))
        if c.check(sorted(registered) == sorted(cases), f"{name}: {len(cases)} test cases, {len(registered)} ctest entries; "
                   f"not registered: {missing}; entries matching no test case: {extra}"):
            print(f"{name}: {len(cases)} test cases = {len(registered)} ctest entries")
    c.finish()

if __name__ == "__main__":
    sys.exit(main())
