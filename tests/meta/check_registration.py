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
import subprocess
import sys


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
    failures, passed = [], 0
    if not executables:
        failures.append("no Catch2 executable listed in " + a.list)
    for name, path in sorted(executables.items()):
        cases = test_cases(path)
        prefix = name + ":"  # TEST_PREFIX "NAME: " reaches ctest without its trailing space
        registered = [e["name"][len(prefix):] for e in entries if e.get("command", [""])[0] == path]
        bad = [c for c in cases if ";" in c]
        if bad:
            failures.append(f"{name}: a test case name holds ';' (ctest would split it): {bad}")
        if not cases:
            failures.append(f"{name}: lists no test case")
        if sorted(registered) != sorted(cases):
            missing = sorted(set(cases) - set(registered))
            extra = sorted(set(registered) - set(cases))
            failures.append(f"{name}: {len(cases)} test cases, {len(registered)} ctest entries; "
                            f"not registered: {missing}; entries matching no test case: {extra}")
        else:
            passed += 1
            print(f"{name}: {len(cases)} test cases = {len(registered)} ctest entries")
    for f in failures:
        print("FAIL:", f)
    print(f"{passed} passed, {len(failures)} failed")
    return 1 if failures or passed == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
