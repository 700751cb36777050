#!/usr/bin/env python3
"""Mutation testing of the joint board's safety code: source mutants, each built and tested.

Each mutant changes one place of the selected functions (firmware/ and common/protocol/): a
comparison moved across its boundary or flipped, + and - swapped, a unary minus dropped, && and
|| swapped, a condition negated, a statement removed, an integer constant moved by one, true and
false swapped. The mutant is built in a copy of the tree (build/mutate/src, so that the working
tree is never changed), only the tests that cover the code are built and run (ninja rebuilds what
the one changed file needs), and the mutant is killed when a test fails, crashes or times out.
A mutant that does not compile is stillborn (counted, not a survivor). Survivors listed in
tools/mutate/equivalent.txt (by file, mutation and the original line's text) with a reason are
reported as equivalent.

  tools/mutate/mutate.py [--jobs N] [--only FILE[:LINE[-LAST]]] [--list] [--rerun PREVIOUS.json]
  prints one JSON object: mutants, killed, survived (file:line, what), equivalent, stillborn
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# What is mutated: the functions of the state machine, watchdog, safe reaction, limits,
# supervision, parameter rules and the E2E checks (the scope's recorder is diagnostics: left out).
TARGETS = {
    # The board's three contexts (firmware/README.md).
    "firmware/src/joint_control.cpp": ["elapsed", "JointControl::reset", "JointControl::enter_safe_stop",
                                       "JointControl::apply", "JointControl::take_command", "JointControl::loop_step",
                                       "JointControl::tick"],
    "firmware/src/joint_background.cpp": ["from_wire", "JointBackground::reset", "JointBackground::refresh_view",
                                          "JointBackground::post", "JointBackground::receive", "JointBackground::handle_upload",
                                          "JointBackground::handle", "JointBackground::count_lost", "JointBackground::ack",
                                          "JointBackground::settle_commit", "JointBackground::after_tick",
                                          "JointBackground::start_save", "JointBackground::step_save", "JointBackground::info_page",
                                          "JointBackground::answer", "JointBackground::answer_boot"],
    "firmware/include/flex/firmware/board_channels.hpp": ["after_request", "accepts_parameters"],
    "firmware/include/flex/firmware/supervisor.hpp": ["Supervisor::check"],
    "firmware/include/flex/firmware/board_limits.hpp": ["RawBounds::outside"],
    "firmware/include/flex/firmware/torque_loop.hpp": ["TorqueLoop::step"],
    "firmware/include/flex/firmware/scope_recorder.hpp": ["ScopeRecorder::triggers", "ScopeRecorder::record", "ScopeRecorder::stop"],
    "firmware/src/supervisor.cpp": ["Supervisor::reset", "Supervisor::start"],
    "firmware/src/board_limits.cpp": ["within", "below", "within_if_set", "design_limits"],
    "firmware/src/param_stager.cpp": ["field", "ParamStager::handle", "ParamStager::settle"],
    "firmware/src/tx_queue.cpp": ["TxQueue::urgent", "TxQueue::count_dropped", "TxQueue::slot"],
    "firmware/src/scope_recorder.cpp": ["ScopeRecorder::arm", "ScopeRecorder::abort"],
    "firmware/src/joint_app.cpp": ["JointApp::create", "JointApp::receive", "JointApp::tick"],
    "firmware/src/motor_residual.cpp": ["design_motor_residual"],
    # The bootloader's update: what it starts, what it writes, which commands it takes.
    "firmware/include/flex/firmware/updater.hpp": ["Updater::decide_boot", "Updater::confirm", "Updater::record", "Updater::receive",
                                                   "Updater::step", "Updater::command", "Updater::take", "Updater::end",
                                                   "Updater::check_slot", "Updater::check_start", "Updater::slot_version",
                                                   "Updater::runs_in", "Updater::save"],
    # The STM32G474's runtime and CAN controller driver (tested against register models).
    "hal/stm32g474/include/flex/hal/stm32g474/runtime.hpp": ["G474Runtime::on_tick", "G474Runtime::on_receive", "G474Runtime::on_error",
                                                             "G474Runtime::background_pass", "G474Runtime::follow_rate"],
    "hal/stm32g474/include/flex/hal/stm32g474/fdcan.hpp": ["G474Fdcan::receive", "G474Fdcan::transmit", "G474Fdcan::recover"],
    "common/src/joint_params.cpp": ["validate"],
    "common/src/protocol/codec.cpp": ["AliveCounter::check", "JointInbox::JointInbox", "JointInbox::reset_counters",
                                      "JointInbox::receive", "NodeInbox::receive", "NodeInbox::reset_counters"],
    "common/src/protocol/layout.cpp": ["decode_raw", "compute_crc", "crc_over"],
    "common/src/protocol/joint_heartbeat.cpp": ["encode_joint_heartbeat", "decode_joint_heartbeat"],
}
# The tests that cover it (Catch2 executables of the host build; -a: stop at the first failure).
TESTS = [["tests/test_firmware_torque_loop", "-a"], ["tests/test_e2e", "-a"], ["tests/test_common", "-a", "[protocol],[params]"],
         ["tests/test_board_info", "-a"], ["tests/test_updater", "-a"], ["tests/test_g474", "-a"]]
TARGET_NAMES = ["test_firmware_torque_loop", "test_e2e", "test_common", "test_board_info", "test_updater", "test_g474"]
TEST_TIMEOUT_S = 120


def function_bodies(lines, names):
    """(first, last) line indices of each named function's body: from its signature at column 0
    to the next '}' at column 0; or, for a member defined inside its class (a class template's,
    "Class::method" with the class's declaration in the file), from the method's signature at the
    class's member indentation (two spaces) to the next '}' at that indentation."""
    spans = []
    classes = {n.split("::")[0] for n in names if "::" in n}
    declared = {c for c in classes if any(re.match(r"(class|struct) " + re.escape(c) + r"\b", l) for l in lines)}
    for i, line in enumerate(lines):
        if not line or line.startswith("//"):
            continue
        member = line.startswith("  ") and not line.startswith("   ")
        if line[0].isspace() and not member:
            continue
        for n in names:
            if member:
                cls, _, method = n.partition("::")
                if cls not in declared or not method:
                    continue
                pattern, end = r"^  [\w:<>&*\s]*\b" + re.escape(method) + r"\(", "  }"
            else:
                pattern, end = r"(^|[\s*&:])" + re.escape(n) + r"\(", "}"
            if re.search(pattern, line) and not line.rstrip().endswith(";"):
                j = i
                while j < len(lines) and lines[j].rstrip() != end:
                    j += 1
                spans.append((i + 1, j))
                break
    return spans


CMP = {" < ": " <= ", " <= ": " < ", " > ": " >= ", " >= ": " > ", " == ": " != ", " != ": " == "}
SWAP = {" + ": " - ", " - ": " + ", " && ": " || ", " || ": " && "}
DECL = re.compile(r"^\s*(const |static |constexpr )*[\w:<>]+[&*]?\s+[\w\[\]]+\s*(=|\{|;|\[)")
ASSIGN = re.compile(r"^\s*([\w.\->\[\]()]+\s*(=|\+=|-=|\|=)[^=]|\+\+|--|[\w.\->\[\]]+\+\+|[\w.:\->]+\(.*\);\s*$)")


def code_part(line):
    """The line without its trailing comment, and the comment."""
    k = line.find("//")
    return (line, "") if k < 0 else (line[:k], line[k:])


def mutants_of_line(line):
    code, comment = code_part(line)
    if not code.strip() or code.strip().startswith("#"):
        return
    for a, b in list(CMP.items()) + list(SWAP.items()):
        for m in re.finditer(re.escape(a), code):
            yield f"'{a.strip()}' -> '{b.strip()}'", code[:m.start()] + b + code[m.end():] + comment
    for m in re.finditer(r"(?<=[(\s,{])-(?=[A-Za-z_(])", code):
        yield "unary '-' removed", code[:m.start()] + code[m.end():] + comment
    for m in re.finditer(r"\b(true|false)\b", code):
        other = "false" if m.group(1) == "true" else "true"
        yield f"{m.group(1)} -> {other}", code[:m.start()] + other + code[m.end():] + comment
    for m in re.finditer(r"(?<![\w.])(\d+)(?![\w.])", code):
        v = int(m.group(1))
        for w in (v + 1, v - 1):
            if w >= 0:
                yield f"constant {v} -> {w}", code[:m.start()] + str(w) + code[m.end():] + comment
    for m in re.finditer(r"\b(if|while) \(", code):
        start = m.end() - 1
        depth = 0
        for k in range(start, len(code)):
            depth += {"(": 1, ")": -1}.get(code[k], 0)
            if depth == 0:
                cond = code[start + 1:k]
                yield f"condition negated", code[:start + 1] + "!(" + cond + ")" + code[k:] + comment
                break
    stripped = code.strip()
    if stripped.endswith(";") and ASSIGN.match(code) and not DECL.match(code) and not stripped.startswith(("return", "break")):
        indent = code[:len(code) - len(code.lstrip())]
        yield "statement removed", indent + ";  // removed: " + stripped + "\n"


def all_mutants(only):
    seen = set()
    for path, names in TARGETS.items():
        lines = open(os.path.join(ROOT, path)).read().split("\n")
        for first, last in function_bodies(lines, names):
            for i in range(first, last):
                if only and not (only[0] == path and (only[1] is None or only[1] <= i + 1 <= only[2])):
                    continue
                for what, new in mutants_of_line(lines[i]):
                    if new != lines[i] and (path, i, what, new) not in seen:
                        seen.add((path, i, what, new))
                        yield {"file": path, "line": i + 1, "what": what, "original": lines[i].strip(), "mutant": new.strip()}


def load_equivalent():
    """FILE | WHAT | THE ORIGINAL LINE | REASON, one a line (# comments); keyed by the line's text,
    not its number, so that edits elsewhere in the file keep the list valid."""
    eq = {}
    p = os.path.join(ROOT, "tools", "mutate", "equivalent.txt")
    for raw in open(p) if os.path.exists(p) else []:
        raw = raw.strip()
        if not raw or raw.startswith("#"):
            continue
        path, what, original, reason = [s.strip() for s in raw.split(" | ", 3)]
        eq[(path, what, original)] = reason
    return eq


def run(cmd, cwd, timeout=None):
    return subprocess.run(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=timeout).returncode


def prepare(work, jobs):
    src = os.path.join(work, "src")
    os.makedirs(src, exist_ok=True)
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split("\n")
    for f in files:
        if f and not f.startswith("build/") and os.path.isfile(os.path.join(ROOT, f)):
            dst = os.path.join(src, f)
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            if not os.path.exists(dst) or open(dst, "rb").read() != open(os.path.join(ROOT, f), "rb").read():
                shutil.copy(os.path.join(ROOT, f), dst)  # a new mtime: the copy is newer than every object built before
    bld = os.path.join(work, "build")
    if not os.path.exists(os.path.join(bld, "CMakeCache.txt")):
        # ASan + UBSan: a mutant that reads past a buffer or overflows is killed, not a survivor.
        sanitize = "-fsanitize=address,undefined -fno-sanitize-recover=all"
        subprocess.run(["cmake", "-S", src, "-B", bld, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release", "-DCMAKE_CXX_FLAGS_RELEASE=-O1",
                        "-DCMAKE_CXX_FLAGS=" + sanitize, "-DCMAKE_EXE_LINKER_FLAGS=" + sanitize, "-DFLEX_BUILD_BENCH=OFF"],
                       check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", bld, "-j", str(jobs), "--target", *TARGET_NAMES], check=True, stdout=subprocess.DEVNULL)
    for t in TESTS:
        if run(t, bld, TEST_TIMEOUT_S) != 0:
            sys.exit(f"mutate: the tests fail on the unmutated code ({' '.join(t)}): fix that first")
    return src, bld


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--only", help="FILE, FILE:LINE or FILE:FIRST-LAST")
    ap.add_argument("--list", action="store_true", help="list the mutants, run nothing")
    ap.add_argument("--rerun", help="a previous run's JSON: test again every mutant it did not kill, and every mutant it did not have")
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "mutate"))
    a = ap.parse_args()
    only = None
    if a.only:
        f, _, lines = a.only.partition(":")
        first, _, last = lines.partition("-")
        only = (f, int(first) if first else None, int(last or first or 0))
    mutants = list(all_mutants(only))
    if a.rerun:
        previous = json.load(open(a.rerun))
        # By file, mutation and the mutated text: line numbers move when the file is edited.
        killed = {(e["at"].rsplit(":", 1)[0], e["what"], e["mutant"]) for e in previous["results"] if e["verdict"] == "killed"}
        carried = [{"at": f"{m['file']}:{m['line']}", "what": m["what"], "mutant": m["mutant"], "verdict": "killed"}
                   for m in mutants if (m["file"], m["what"], m["mutant"]) in killed]
        mutants = [m for m in mutants if (m["file"], m["what"], m["mutant"]) not in killed]
    if a.list:
        for m in mutants:
            print(f"{m['file']}:{m['line']}: {m['what']}: {m['mutant']}")
        print(f"{len(mutants)} mutants")
        return 0
    if not mutants and not a.rerun:
        sys.exit("mutate: no mutant (nothing selected)")
    src, bld = prepare(a.work, a.jobs)
    equivalent = load_equivalent()
    result = {"mutants": len(mutants), "killed": 0, "stillborn": 0, "survived": [], "equivalent": [], "seconds": 0.0, "results": []}
    if a.rerun:  # what the previous run killed, and the current code still has, counts as killed
        result["mutants"] += len(carried)
        result["killed"] = result["killed_in_previous_run"] = len(carried)
        result["results"] = carried
    started = time.monotonic()
    for n, m in enumerate(mutants, 1):
        path = os.path.join(src, m["file"])
        original = open(path).read()
        lines = original.split("\n")
        lines[m["line"] - 1] = next(new for what, new in mutants_of_line(lines[m["line"] - 1])
                                    if what == m["what"] and new.strip() == m["mutant"])
        try:
            open(path, "w").write("\n".join(lines))
            if run(["cmake", "--build", bld, "-j", str(a.jobs), "--target", *TARGET_NAMES], bld) != 0:
                result["stillborn"] += 1
                verdict = "stillborn"
            else:
                verdict = "survived"
                for t in TESTS:
                    try:
                        if run(t, bld, TEST_TIMEOUT_S) != 0:
                            verdict = "killed"
                            break
                    except subprocess.TimeoutExpired:
                        verdict = "killed"
                        break
        finally:
            open(path, "w").write(original)
        loc = f"{m['file']}:{m['line']}"
        result["results"].append({"at": loc, "what": m["what"], "mutant": m["mutant"], "verdict": verdict})
        if verdict == "killed":
            result["killed"] += 1
        elif verdict == "survived":
            entry = {"at": loc, "what": m["what"], "original": m["original"], "mutant": m["mutant"]}
            reason = equivalent.get((m["file"], m["what"], m["original"]))
            if reason:
                entry["reason"] = reason
                result["equivalent"].append(entry)
            else:
                result["survived"].append(entry)
        print(f"mutate: {n}/{len(mutants)} {loc} {m['what']}: {verdict}", file=sys.stderr, flush=True)
    # The unmutated objects back in place for the next run.
    run(["cmake", "--build", bld, "-j", str(a.jobs), "--target", *TARGET_NAMES], bld)
    result["seconds"] = round(time.monotonic() - started, 1)
    print(json.dumps(result, indent=2))
    return 0 if not result["survived"] else 1


if __name__ == "__main__":
    sys.exit(main())
