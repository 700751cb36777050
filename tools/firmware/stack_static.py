#!/usr/bin/env python3
"""The stack's static worst case of a Cortex-M image over its call graph, as JSON.

Frames: GCC's call graph (-fcallgraph-info=su: "N bytes (static|dynamic|dynamic,bounded)" per
node, merged by title, the largest kept) of the objects the image's .map links; for the rest
(newlib, libgcc) the disassembly's push, stmdb sp!, vpush, sub sp, [sp, #-N]! summed over the body.
Calls: the .ci edges and the code's bl/b into another function (a naked handler's tail branch is
in the code only; hand-written code may run on into the next). Keyed by address: aliases merge.
Unbounded, listed by name: recursion, a "dynamic" frame, a callee without a frame, and an indirect
call (__indirect_call, blx/bx rN) that INDIRECT does not resolve: the firmware's few calls through
a pointer, each reviewed, reach only the virtual functions (in the image's vtables) that its entry
names; Reset_Handler's: the .init_array entries.

The total: the thread (Reset_Handler: start-up, constructors, main), then per preemption level its
worst handler + an exception frame of 104 bytes (the background uses the FPU: lazy stacking
reserves the extended frame) + 4 of alignment (CCR.STKALIGN). Application: CAN (FDCAN1_IT0 | IT1,
priority 1, not nesting), control (TIM6_DAC, 0), a fault at the deepest point (HardFault | NMI);
the bootloader: SysTick, a fault.

  stack_static.py --elf IMAGE.elf --objects DIR [--objects DIR ...] [--root NAME ...] [--json]
A line per root and the total (--json: everything); exit 1 if no .ci file was found. As a library:
worst_stack(ci_dirs_or_files, elf_path, roots=None) returns the dict."""
import argparse
import bisect
import glob
import json
import os
import re
import subprocess
import sys

EXCEPTION_FRAME = 104  # 8 basic words + 18 FP words (s0-s15, FPSCR, reserved): ARMv7-M B1.5.7
ALIGN_PAD = 4          # the frame starts 8-byte aligned: up to one word of padding per entry
APP_LEVELS = [["FDCAN1_IT0_IRQHandler", "FDCAN1_IT1_IRQHandler"], ["TIM6_DAC_IRQHandler"], ["HardFault_Handler", "NMI_Handler"]]
BOOT_LEVELS = [["SysTick_Handler"], ["HardFault_Handler", "NMI_Handler"]]
THREAD = "Reset_Handler"
# The indirect calls the firmware makes, reviewed: a caller (its demangled name's start) -> what it
# may call through a pointer (patterns over the demangled names of the image's virtual functions).
INDIRECT = {
    "flex::fw::JointBackground::after_tick(": [r"ParamsStorage.*::step\(\)$"],         # storage_->step(), inlined
    "flex::fw::JointBackground::step_save(": [r"ParamsStorage.*::step\(\)$"],          # storage_->step() (-Os)
    "flex::fw::JointBackground::start_save(": [r"ParamsStorage.*::begin_save\("],       # storage_->begin_save()
    "flex::boot::check_image(": [r"::read\(unsigned int, unsigned char\*, unsigned int\) const$"],  # ImageSource::read
}
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONDITIONS = "eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al"
CALL_OR_BRANCH = re.compile(rf"^bl?({CONDITIONS})?$")  # bl, bleq, b, bne ... (bls, ble: branches)


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout


def sections(elf):
    """objdump -h: name -> size, vma, lma, file offset, flags."""
    out, lines = {}, run(["arm-none-eabi-objdump", "-h", elf]).splitlines()
    for i, line in enumerate(lines):
        p = line.split()
        if len(p) == 7 and p[0].isdigit():
            out[p[1]] = {"size": int(p[2], 16), "vma": int(p[3], 16), "lma": int(p[4], 16), "offset": int(p[5], 16),
                         "flags": {f.strip() for f in lines[i + 1].split(",")}}
    return out


def words_at(elf, secs, address, size):
    """The little-endian words the file holds at [address, address + size) of a loaded section."""
    for s in secs.values():
        if "CONTENTS" in s["flags"] and "ALLOC" in s["flags"] and s["vma"] <= address < s["vma"] + s["size"]:
            with open(elf, "rb") as f:
                f.seek(s["offset"] + address - s["vma"])
                data = f.read(size)
            return [int.from_bytes(data[i:i + 4], "little") for i in range(0, len(data) - 3, 4)]
    return []


def symbols(elf):
    """nm -S: name -> [(address without the thumb bit, size, type)] of the defined symbols."""
    out = {}
    for line in run(["arm-none-eabi-nm", "-S", elf]).splitlines():
        p = line.split()
        if len(p) in (3, 4):
            out.setdefault(p[-1], []).append((int(p[0], 16) & ~1, int(p[1], 16) if len(p) == 4 else 0, p[-2]))
    return out


def linked_ci(dirs, map_path):
    """The .ci files under dirs of the objects that the map says the image links."""
    files = [f for d in dirs for f in glob.glob(os.path.join(d, "**", "*.ci"), recursive=True)]
    if not os.path.exists(map_path):
        return files
    text = open(map_path).read()
    loads = [os.sep + os.path.normpath(p) for p in re.findall(r"^LOAD (\S+\.obj)$", text, re.M)]
    members = {(f"{os.sep}CMakeFiles{os.sep}{lib[3:]}.dir{os.sep}", m) for lib, m in re.findall(r"^\S*?([^/\s]+)\.a\((\S+\.obj)\)$", text, re.M)}
    objs = {f: os.path.abspath(f[:-3] + ".obj") for f in files}
    return [f for f, o in objs.items() if any(o.endswith(p) for p in loads) or any(d in o and os.path.basename(o) == m for d, m in members)]


def parse_ci(files):
    """title -> (bytes, kind), the largest frame of the title's nodes; edges (source, target, site)."""
    frames, edges = {}, []
    for path in files:
        text = open(path).read()
        for title, label in re.findall(r'node: \{ title: "([^"]+)" label: "([^"]*)"', text):
            b = re.search(r"\\n(\d+) bytes \(([^)]*)\)", label)
            if b and int(b.group(1)) >= frames.get(title, (-1, ""))[0]:
                frames[title] = (int(b.group(1)), b.group(2))
        edges += re.findall(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"(?: label: "([^"]*)")?', text)
    return frames, edges


def disassembly(elf):
    """address -> (label, [(address, mnemonic without .w/.n, operands)]) per symbol objdump shows."""
    funcs, cur = {}, None
    for line in run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf]).splitlines():
        m = re.match(r"^([0-9a-f]+) <(.+)>:$", line)
        if m:
            cur = funcs.setdefault(int(m.group(1), 16), (m.group(2), []))
            continue
        m = re.match(r"^\s+([0-9a-f]+):\t(\S+)\s*(.*)$", line)
        if m and cur and not m.group(2).startswith("."):  # .word: a literal pool
            cur[1].append((int(m.group(1), 16), m.group(2).split(".")[0], m.group(3).split("@")[0].strip()))
    return funcs


def register_bytes(args):
    """{r4, r5, lr}: 4 each; {d8-d15}: 8 each; {s16-s31}: 4 each."""
    total = 0
    for r in args[args.find("{") + 1:args.find("}")].replace(" ", "").split(","):
        lo, _, hi = r.partition("-")
        total += (8 if lo.startswith("d") else 4) * ((int(hi[1:]) - int(lo[1:]) + 1) if hi else 1)
    return total


def code_frame(insns):
    """The bytes the body pushes; None if it moves sp by a register (not bounded)."""
    total = 0
    for _, op, args in insns:
        imm = re.search(r"\[sp, #-(\d+)\]!|^sp, (?:sp, )?#(\d+)$", args)
        if op in ("push", "vpush") or (op in ("stmdb", "stmfd", "vstmdb") and args.startswith("sp!")):
            total += register_bytes(args)
        elif (op.startswith("str") or op in ("sub", "subw")) and imm:
            total += int(imm.group(1) or imm.group(2))
        elif op in ("sub", "subw", "mov") and args.startswith("sp,"):
            return None
    return total


def call_graph(files, elf):
    """Per function address: frame (bytes, kind), callees, marks (kind, detail) of what is unbounded."""
    frames, edges = parse_ci(files)
    syms, funcs, secs = symbols(elf), disassembly(elf), sections(elf)
    starts = sorted(funcs)
    addrs = lambda title: sorted({a for a, _, t in syms.get(title.rsplit(":", 1)[-1], []) if t in "TtW" and a in funcs})  # noqa: E731
    g = {"funcs": funcs, "addrs": addrs, "frame": {}, "calls": {a: set() for a in funcs}, "marks": {a: set() for a in funcs}}
    for title, (b, kind) in frames.items():
        for a in addrs(title):
            if b >= g["frame"].get(a, (-1, ""))[0]:
                g["frame"][a] = (b, kind)
    for src, dst, site in edges:
        for a in addrs(src):
            if dst == "__indirect_call":
                g["marks"][a].add(("indirect call", site.replace(REPO + os.sep, "")))
            elif addrs(dst):
                g["calls"][a].update(addrs(dst))
            elif dst.rsplit(":", 1)[-1] in syms:
                g["marks"][a].add(("no frame for callee", dst.rsplit(":", 1)[-1]))
            # else: a callee the image does not define at all: the edge is from a copy of an inline
            # or template function the linker discarded (the kept copy's calls are in the code:
            # the disassembly's edges below), since linked code cannot call an undefined function.
    for a, (_, insns) in funcs.items():
        hand_off = any(op == "msr" and args.startswith("MSP") for _, op, args in insns)  # a new stack, then bx
        for at, op, args in insns:
            target = re.match(r"^([0-9a-f]+) <", args)
            if target and CALL_OR_BRANCH.match(op):
                callee = starts[bisect.bisect_right(starts, int(target.group(1), 16)) - 1]
                if callee != a:
                    g["calls"][a].add(callee)
            elif op == "blx" or (op == "bx" and args != "lr" and not hand_off):
                g["marks"][a].add(("indirect call", f"0x{at:08x}"))
        if a not in g["frame"]:  # not GCC's: may run on into the next function
            body = [i for i in insns if i[1] != "nop"]
            following = bisect.bisect_right(starts, a)
            stops = body and (body[-1][1] in ("b", "bx") or "pc}" in body[-1][2] or body[-1][2].startswith("pc,"))  # pop/ldr pc
            if body and not stops and following < len(starts):
                g["calls"][a].add(starts[following])
            b = code_frame(insns)
            g["frame"][a] = (b, "objdump") if b is not None else (0, "dynamic")
    lo, hi = (syms.get(n, [(0, 0, "")])[0][0] for n in ("__init_array_start", "__init_array_end"))
    g["init"] = {w & ~1 for w in words_at(elf, secs, lo, hi - lo)}
    g["vtable"] = {w & ~1 for n, v in syms.items() if n.startswith("_ZTV") for a, size, _ in v for w in words_at(elf, secs, a, size)} & set(funcs)
    return g


def indirect_targets(g, a):
    """The virtual functions INDIRECT lets a's indirect calls reach; empty: not resolved."""
    name = g["names"].get(g["funcs"][a][0], "")
    patterns = next((v for k, v in INDIRECT.items() if name.startswith(k)), [])
    return {v for v in g["vtable"] if any(re.search(p, g["names"].get(g["funcs"][v][0], "")) for p in patterns)}


def deepest(g, a, memo, onstack=()):
    """(bytes, path, unbounded {(kind, function, detail)}) from a."""
    if a in onstack:
        return 0, [], {("recursion", "", " -> ".join(g["funcs"][x][0] for x in onstack[onstack.index(a):] + (a,)))}
    if a not in memo:
        b, kind = g["frame"][a]
        indirect = {m for m in g["marks"][a] if m[0] == "indirect call"}
        callees, own = set(g["calls"][a]), (g["marks"][a] - indirect) | ({("dynamic frame", "")} if kind == "dynamic" else set())
        if indirect and a in g["addrs"](THREAD):
            callees |= g["init"]  # the start-up's one indirect call: the constructors' loop
        elif indirect and indirect_targets(g, a):
            callees |= indirect_targets(g, a)
        else:
            own |= indirect
        best, unbounded = (0, []), {(k, g["funcs"][a][0], d) for k, d in own}
        for c in sorted(callees):
            cb, cp, cu = deepest(g, c, memo, onstack + (a,))
            unbounded |= cu
            best = max(best, (cb, cp), key=lambda x: x[0])
        memo[a] = (b + best[0], [a] + best[1], unbounded)
    return memo[a]


def worst_stack(ci_dirs_or_files, elf_path, roots=None):
    """Per root the deepest path; with the default roots (the image's handlers), the total."""
    ci_dirs_or_files = [ci_dirs_or_files] if isinstance(ci_dirs_or_files, str) else ci_dirs_or_files
    dirs = [p for p in ci_dirs_or_files if os.path.isdir(p)]
    files = [p for p in ci_dirs_or_files if not os.path.isdir(p)] + linked_ci(dirs, os.path.splitext(elf_path)[0] + ".map")
    g = call_graph(files, elf_path)
    g["names"] = names = demangle(sorted({label for label, _ in g["funcs"].values()}))
    app = g["addrs"]("FDCAN1_IT0_IRQHandler") != g["addrs"]("Default_Handler")  # the bootloader has no CAN handler
    levels = (APP_LEVELS if app else BOOT_LEVELS) if roots is None else []
    roots = roots or [THREAD, "main"] + sum(levels, [])
    result, memo = {"image": os.path.basename(elf_path), "ci_files": len(files), "roots": {}}, {}
    for r in roots:
        if not g["addrs"](r):
            result["roots"][r] = {"worst_bytes": None, "bounded": False, "unbounded": [f"no function {r} in the image"]}
            continue
        b, path, unb = deepest(g, g["addrs"](r)[0], memo)
        result["roots"][r] = entry = {"worst_bytes": b, "bounded": not unb, "unbounded": describe(unb, names),
                                      "path": [{"function": names[g["funcs"][a][0]], "frame": g["frame"][a][0]} for a in path]}
    if levels and all(result["roots"][h]["worst_bytes"] is not None for h in [THREAD] + sum(levels, [])):
        per_level = EXCEPTION_FRAME + ALIGN_PAD
        total = lambda key: result["roots"][THREAD][key] + sum(max(result["roots"][h][key] for h in lv) + per_level for lv in levels)  # noqa: E731
        result.update({"exception_frame_bytes": EXCEPTION_FRAME, "alignment_pad_bytes": ALIGN_PAD,
                       "total_bytes": total("worst_bytes"),
                       "total_definition": f"{THREAD} + per level ({', then '.join(' | '.join(lv) for lv in levels)}): "
                                           f"the level's worst + {per_level} (an FPU exception frame + alignment)"})
    result["unbounded"] = sorted({u for r in result["roots"].values() for u in r["unbounded"]})
    result["bounded"] = not result["unbounded"]
    result["virtual_functions"] = sorted(names[g["funcs"][a][0]] for a in g["vtable"])
    result["indirect_calls_resolved"] = {names[g["funcs"][a][0]]: sorted(names[g["funcs"][t][0]] for t in indirect_targets(g, a))
                                         for a in g["funcs"] if any(m[0] == "indirect call" for m in g["marks"][a]) and indirect_targets(g, a)}
    return result


def describe(unbounded, names):
    """One line per kind and function, its sites together."""
    sites = {}
    for kind, f, detail in unbounded:
        detail = " -> ".join(names.get(x, x) for x in detail.split(" -> ")) if kind == "recursion" else detail
        sites.setdefault((kind, names.get(f, f)), set()).add(detail)
    return [f"{k}{': ' + f if f else ''}" + (f" ({', '.join(sorted(d for d in ds if d))})" if any(ds) else "")
            for (k, f), ds in sorted(sites.items())]


def demangle(labels):
    """objdump's labels (clones too: .isra.0, .part.0) demangled by c++filt, one call."""
    return dict(zip(labels, run(["arm-none-eabi-c++filt"] + labels).splitlines())) if labels else {}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--elf", required=True)
    ap.add_argument("--objects", action="append", required=True, help="a build dir with the .ci files (repeatable)")
    ap.add_argument("--root", action="append", help="default: the thread and the image's handlers, with the total")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    if not os.path.exists(a.elf):
        print(json.dumps({"error": f"no image at {a.elf}"}))
        return 1
    r = worst_stack(a.objects, a.elf, a.root)
    if a.json:
        print(json.dumps(r, indent=1))
    else:
        for name, e in r["roots"].items():
            print(f"{name}: {e['worst_bytes']} bytes" + (f" (unbounded: {'; '.join(e['unbounded'])})" if e["unbounded"] else ""))
        if "total_bytes" in r:
            print(f"total: {r['total_bytes']} bytes = {r['total_definition']}")
    if r["ci_files"] == 0:  # frames from the disassembly alone: not what this is for
        print(f"no .ci file of the image's objects under {a.objects} (built with -fcallgraph-info=su?)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
