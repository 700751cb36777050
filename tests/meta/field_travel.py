#!/usr/bin/python3
"""A new torque-loop parameter, added in one place, reaches every place a parameter set goes.

In a copy of the tree (the working tree is never changed) one field is added to TorqueLoopParams:
its member, its wire number and its kTorqueLoopFields entry, all in
common/include/flex/common/joint_params.hpp. Nothing else is edited. The copy is built (-O0, the
few targets needed) and then:
  - tests/meta/field_travel_check.cpp checks validation, the persistent record and its CRC, the
    binary32 prediction, a robot's board set-up, `flexctl board-config`'s text and header, and
    `flexctl params`' keys and changes;
  - the copy's own test_board_client (a set written over CAN whole, read back, the board's CRC
    equal to the node's) and test_board_info (every field readable from the board) pass with it;
  - the copy's test_board_setup refuses the committed generated header (it lacks the field) until
    it is regenerated with the copy's `flexctl board-config --format cpp`, and then passes.

  field_travel.py --source SRC --work DIR      prints one JSON object; exit 0 when all hold
"""
import argparse
import json
import os
import shutil
import subprocess
import sys

HEADER = "common/include/flex/common/joint_params.hpp"
GENERATED = "hal/mps2_an386/include/flex/hal/mps2_an386/default_robot_boards.hpp"
EDITS = [  # (after this text, insert this): the one place a field is added
    ("  double residual_bandwidth_rad_per_s = 50.0;", "\n  double travel_check_Nm = 0.25;  // tests/meta/field_travel.py"),
    ("  kResidualBandwidth,", "\n  kTravelCheck,"),
    ('"residual_bandwidth_rad_per_s", false},', '\n    {TorqueLoopField::kTravelCheck, &TorqueLoopParams::travel_check_Nm, "travel_check_Nm", false},'),
]


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    src, build = os.path.join(a.work, "src"), os.path.join(a.work, "build")
    shutil.rmtree(src, ignore_errors=True)
    files = run(["git", "-C", a.source, "ls-files", "-z", "--cached", "--others", "--exclude-standard"]).stdout.split("\0")
    for rel in filter(None, files):
        if os.path.isfile(os.path.join(a.source, rel)):
            os.makedirs(os.path.dirname(os.path.join(src, rel)) or src, exist_ok=True)
            shutil.copy2(os.path.join(a.source, rel), os.path.join(src, rel))
    with open(os.path.join(src, HEADER)) as f:
        text = f.read()
    for anchor, addition in EDITS:
        if text.count(anchor) != 1:
            print(json.dumps({"error": f"{HEADER}: the anchor {anchor!r} is not there once"}))
            return 1
        text = text.replace(anchor, anchor + addition)
    with open(os.path.join(src, HEADER), "w") as f:
        f.write(text)
    with open(os.path.join(src, "tests", "CMakeLists.txt"), "a") as f:
        f.write("\nadd_executable(field_travel_check meta/field_travel_check.cpp)\n"
                "target_link_libraries(field_travel_check PRIVATE flex_robot flex_boards)\n")

    result = {"added": "travel_check_Nm", "edited": [HEADER]}
    r = run(["cmake", "-S", src, "-B", build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Debug", "-DCMAKE_CXX_FLAGS_DEBUG=-O0",
             "-DFLEX_BUILD_BENCH=OFF", "-DFLEX_PYTHON=OFF"])
    if r.returncode != 0:
        print(json.dumps({**result, "error": "configure: " + r.stderr[-1500:]}))
        return 1
    targets = ["field_travel_check", "test_board_client", "test_board_info", "test_scenarios_lib", "flexctl"]
    r = run(["ninja", "-C", build, *targets])
    if r.returncode != 0:
        print(json.dumps({**result, "error": "build: " + r.stdout[-3000:]}))
        return 1
    checks = {}
    r = run([os.path.join(build, "tests", "field_travel_check")], cwd=src)
    checks["field_travel_check"] = {"passed": r.returncode == 0, "lines": r.stdout.splitlines()}
    for test in ("test_board_client", "test_board_info"):
        r = run([os.path.join(build, "tests", test)], cwd=src)
        checks[test] = {"passed": r.returncode == 0, "summary": (r.stdout.strip().splitlines() or [""])[-1]}
    setup = [os.path.join(build, "tests", "test_scenarios_lib"), "board set-up*"]
    r = run(setup, cwd=src)
    checks["test_board_setup with the committed header"] = {"refused": r.returncode != 0}
    r = run([os.path.join(build, "tools", "flexctl"), "board-config", "--format", "cpp"], cwd=src)
    with open(os.path.join(src, GENERATED), "w") as f:
        f.write(r.stdout)
    r = run(["ninja", "-C", build, "test_scenarios_lib"])
    r = run(setup, cwd=src) if r.returncode == 0 else r
    checks["test_board_setup once regenerated"] = {"passed": r.returncode == 0, "summary": (r.stdout.strip().splitlines() or [""])[-1]}
    ok = (checks["field_travel_check"]["passed"] and checks["test_board_client"]["passed"] and checks["test_board_info"]["passed"]
          and checks["test_board_setup with the committed header"]["refused"] and checks["test_board_setup once regenerated"]["passed"])
    print(json.dumps({**result, "checks": checks, "passed": ok}, indent=2))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
