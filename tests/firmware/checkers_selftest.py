#!/usr/bin/env python3
"""The firmware checkers can fail: each kind of defect that stack_static.py and g474_image_check.py
look for, put in on purpose, is caught.

stack_static.worst_stack over small programs built here (the g474 flags, -fcallgraph-info=su,
-nostdlib, linked at 0x08000000, entry Reset_Handler):
  - a 600-byte local array called from Reset_Handler: on the deepest path, its frame >= 600;
  - a recursive function (direct, and a -> b -> a), an alloca and a VLA (dynamic frames), a call
    through a function pointer INDIRECT does not name: each unbounded, by name, from Reset_Handler
    and from the function itself as the root;
  - a program without those: bounded, its worst case the sum of the .su frames along its path.
g474_image_check.py --check over copies of the g474 build's four images (.elf + .map; the .ci files
from the build, --objects): the copy passes; a copy without the .ci files fails; and a copy with
  (a) the TIM6_DAC vector (word 16 + 54) set to Default_Handler | 1,
  (b) the initial SP (word 0) outside RAM,
  (c) the slot-0 image replaced by the slot-1 image (its link address, its region),
fails with the message of that defect, and only about the image broken.

  checkers_selftest.py --g474-build build/g474
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.path.join(HERE, "..", "..", "tools", "firmware")
sys.path.insert(0, os.path.join(HERE, "..", "support"))
sys.path.insert(0, TOOLS)
from checks import Checks  # noqa: E402
from stack_static import sections, symbols, words_at, worst_stack  # noqa: E402

CXX = "arm-none-eabi-g++"
CFLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16", "-O1", "-fstack-usage",
          "-fcallgraph-info=su", "-ffreestanding", "-fno-exceptions", "-fno-rtti"]
LDFLAGS = ["-nostartfiles", "-nostdlib", "-Wl,-Ttext=0x08000000", "-Wl,--entry=Reset_Handler"]

# Every defect stack_static.py reports as unbounded, each in a function of its own.
DEFECTS = r"""
extern "C" void Reset_Handler();
volatile int sink;
__attribute__((noinline)) void deep_frame(int n) { volatile char buf[600]; buf[n] = 1; sink = buf[n / 2]; }
__attribute__((noinline)) int recurse(int n) { volatile char b[8]; b[0] = n; return n > 0 ? recurse(n - 1) + b[0] : 0; }
__attribute__((noinline)) int pong(int n);
__attribute__((noinline)) int ping(int n) { return n > 0 ? pong(n - 1) + 1 : 0; }
__attribute__((noinline)) int pong(int n) { return n > 0 ? ping(n - 1) + 2 : 0; }
__attribute__((noinline)) void alloca_frame(int n) {
  char* p = static_cast<char*>(__builtin_alloca(n)); p[0] = 1; sink = p[n - 1];
}
__attribute__((noinline)) void vla_frame(int n) { volatile char v[n]; v[0] = 1; sink = v[n - 1]; }
void pointed_to() { sink = 3; }
void (*volatile pointer)() = pointed_to;
__attribute__((noinline)) void unreviewed_indirect() { pointer(); }
extern "C" void Reset_Handler() {
  deep_frame(sink);
  sink = recurse(sink);
  sink = ping(sink);
  alloca_frame(sink);
  vla_frame(sink);
  unreviewed_indirect();
  for (;;) {}
}
"""
# name in the result -> the kind stack_static.describe() starts its line with
UNBOUNDED = {"recurse(int)": "recursion", "ping(int)": "recursion", "alloca_frame(int)": "dynamic frame",
             "vla_frame(int)": "dynamic frame", "unreviewed_indirect()": "indirect call"}

# The same shape without the defects: Reset_Handler -> outer -> inner is the deepest path.
CLEAN = r"""
extern "C" void Reset_Handler();
volatile int sink;
__attribute__((noinline)) void inner(int n) { volatile char buf[200]; buf[n] = 1; sink = buf[n / 2]; }
__attribute__((noinline)) void outer(int n) { volatile int a[20]; a[n] = n; inner(a[n / 2]); sink = a[1]; }
__attribute__((noinline)) void shallow(int n) { volatile char b[64]; b[n] = 2; sink = b[0]; }
extern "C" void Reset_Handler() {
  outer(sink);
  shallow(sink);
  for (;;) {}
}
"""
CLEAN_PATH = ["Reset_Handler", "outer(int)", "inner(int)"]


def build(c, tmp, name, source):
    """The program's .elf, .ci and .su; None (a failed check) if it did not build."""
    cpp, obj, elf = (os.path.join(tmp, name + ext) for ext in (".cpp", ".o", ".elf"))
    with open(cpp, "w") as f:
        f.write(source)
    try:
        r = subprocess.run([CXX, *CFLAGS, "-c", cpp, "-o", obj], capture_output=True, text=True, cwd=tmp)
        if r.returncode == 0:
            r = subprocess.run([CXX, *CFLAGS, *LDFLAGS, obj, "-o", elf], capture_output=True, text=True, cwd=tmp)
    except FileNotFoundError as e:
        c.check(False, f"{name}: {CXX}: {e}")
        return None
    ci, su = os.path.join(tmp, name + ".ci"), os.path.join(tmp, name + ".su")
    ok = r.returncode == 0 and all(os.path.exists(p) for p in (elf, ci, su))
    return (elf, ci, su) if c.check(ok, f"{name}: builds with {CXX}: {r.stderr[-600:]}") else None


def su_frames(su):
    """The .su figures: 'void inner(int)' -> 200."""
    out = {}
    for line in open(su):
        p = line.rstrip("\n").split("\t")
        if len(p) == 3:
            out[p[0].split(":", 3)[-1]] = (int(p[1]), p[2])
    return out


def su_frame(frames, function):
    """The .su figure of a function as stack_static names it: demangled, without its return type
    ('inner(int)' is the .su's 'void inner(int)'); an extern "C" one without its parameters."""
    hits = [v for k, v in frames.items() if k.split(" ", 1)[-1] in (function, function + "()")]
    return hits[0] if len(hits) == 1 else None


def symbol_names(elf):
    """Demangled name -> the symbol (a root of worst_stack is a symbol: 'recurse(int)' -> _Z7recursei)."""
    syms = sorted(symbols(elf))
    r = subprocess.run(["arm-none-eabi-c++filt", *syms], capture_output=True, text=True, check=True)
    return dict(zip(r.stdout.splitlines(), syms))


def stack_defects(c, tmp):
    built = build(c, tmp, "defects", DEFECTS)
    if not built:
        return
    elf, ci, su = built
    r = worst_stack([ci], elf, ["Reset_Handler"])["roots"]["Reset_Handler"]
    path = [(p["function"], p["frame"]) for p in r.get("path", [])]
    sym = symbol_names(elf)
    root = lambda function: worst_stack([ci], elf, [sym.get(function, function)])["roots"][sym.get(function, function)]  # noqa: E731
    c.check(r["bounded"] is False, f"defects: Reset_Handler unbounded: {r}")
    c.check(("deep_frame(int)", su_frame(su_frames(su), "deep_frame(int)")[0]) in path
            and dict(path).get("deep_frame(int)", 0) >= 600,
            f"defects: the 600-byte frame of deep_frame on Reset_Handler's deepest path: {path}")
    c.check(r["worst_bytes"] is not None and r["worst_bytes"] >= 600 + dict(path).get("Reset_Handler", 0),
            f"defects: the worst case {r['worst_bytes']} bytes counts the 600-byte frame")
    for function, kind in UNBOUNDED.items():
        lines = [u for u in r["unbounded"] if u.startswith(kind) and function in u]
        c.check(lines, f"defects: {kind} in {function} reported from Reset_Handler: {r['unbounded']}")
        own = root(function)
        c.check(own["bounded"] is False and any(u.startswith(kind) and function in u for u in own["unbounded"]),
                f"defects: {function} as the root: bounded {own['bounded']}, {own['unbounded']}")
    c.check(any("pong(int)" in u for u in r["unbounded"] if u.startswith("recursion")),
            f"defects: the cycle ping -> pong -> ping named: {r['unbounded']}")
    # What is not a defect is not reported: the 600-byte leaf and the pointer's target alone are bounded.
    for function in ("deep_frame(int)", "pointed_to()"):
        own = root(function)
        c.check(own["bounded"] is True, f"defects: {function} alone is bounded: {own['unbounded']}")


def stack_clean(c, tmp):
    built = build(c, tmp, "clean", CLEAN)
    if not built:
        return
    elf, ci, su = built
    result = worst_stack([ci], elf, ["Reset_Handler"])
    r = result["roots"]["Reset_Handler"]
    c.check(result["ci_files"] == 1, f"clean: the .ci file read: {result['ci_files']}")
    c.check(r["bounded"] is True and r["unbounded"] == [], f"clean: bounded: {r['unbounded']}")
    path = [(p["function"], p["frame"]) for p in r.get("path", [])]
    c.check([f for f, _ in path] == CLEAN_PATH, f"clean: the deepest path {CLEAN_PATH}: {path}")
    frames = su_frames(su)
    su_path = [su_frame(frames, f) for f in CLEAN_PATH]
    c.check(all(s is not None and s[1] == "static" for s in su_path), f"clean: static .su figures for {CLEAN_PATH}: {frames}")
    if all(s is not None for s in su_path):
        c.check([b for _, b in path] == [s[0] for s in su_path], f"clean: the path's frames {path} are the .su's {su_path}")
        c.check(r["worst_bytes"] == sum(s[0] for s in su_path),
                f"clean: the worst case {r['worst_bytes']} = the .su frames along the path {[s[0] for s in su_path]}")
        c.check(su_path[2][0] >= 200, f"clean: inner's 200-byte array in its frame: {su_path[2]}")


IMAGES = ["joint-board-g474.elf", "joint-board-g474-slot0.elf", "joint-board-g474-slot1.elf", "joint-boot-g474.elf"]


def image_check(tmp, name, objects):
    """g474_image_check.py --check over tmp/name: (exit code, the FAIL lines, the output's tail)."""
    cmd = [sys.executable, os.path.join(TOOLS, "g474_image_check.py"), "--dir", os.path.join(tmp, name), "--check"]
    r = subprocess.run(cmd + (["--objects", objects] if objects else []), capture_output=True, text=True, timeout=120)
    fails = [line[len("FAIL: "):] for line in r.stdout.splitlines() if line.startswith("FAIL: ")]
    return r.returncode, fails, (r.stdout + r.stderr)[-400:]


def copy_images(c, hal, tmp, name):
    d = os.path.join(tmp, name)
    os.makedirs(d)
    for elf in IMAGES:
        for f in (elf, elf[:-4] + ".map"):
            shutil.copy(os.path.join(hal, f), d)
    return d


def patch_vector_word(elf, word, value):
    """Word `word` of .isr_vector := value, in the file (its offset from objdump -h)."""
    vt = sections(elf)[".isr_vector"]
    with open(elf, "r+b") as f:
        f.seek(vt["offset"] + 4 * word)
        f.write(value.to_bytes(4, "little"))
    return words_at(elf, sections(elf), vt["vma"] + 4 * word, 4) == [value]


def broken(c, what, rc, fails, tail, image, wanted):
    """A broken copy: exit 1, every wanted message (a regex) among the failures, none about another image."""
    c.check(rc == 1, f"{what}: --check exits 1, not {rc}: {tail}")
    for w in wanted:
        c.check(any(re.fullmatch(w, f) for f in fails), f"{what}: the failure /{w}/ among {fails}")
    c.check(fails and all(f.startswith(image + ":") for f in fails), f"{what}: only {image} fails: {fails}")


def images(c, g474, tmp):
    hal, objects = os.path.join(g474, "hal"), os.path.abspath(g474)
    missing = [f for e in IMAGES for f in (e, e[:-4] + ".map") if not os.path.exists(os.path.join(hal, f))]
    if not c.check(not missing, f"the g474 build's images in {hal}: missing {missing} (cmake --build {g474})"):
        return
    # The copy as built: passes, and with the build's .ci files (through the copied .map).
    copy_images(c, hal, tmp, "intact")
    rc, fails, tail = image_check(tmp, "intact", objects)
    c.check(rc == 0 and not fails, f"intact copy: --check exits 0, not {rc}: {fails} {tail}")
    # Without the .ci files (--objects defaults to the copy's parent): the stack is not analysed, a failure.
    rc, fails, tail = image_check(tmp, "intact", None)
    c.check(rc == 1 and any("no .ci file of its objects" in f for f in fails), f"without the .ci files: exit {rc}: {fails[:4]}")

    # (a) TIM6_DAC (IRQ 54) to Default_Handler in the application: the control loop's interrupt lost.
    app = os.path.join(copy_images(c, hal, tmp, "tim6"), "joint-board-g474.elf")
    syms = symbols(app)
    default, tim6 = syms["Default_Handler"][0][0] | 1, syms["TIM6_DAC_IRQHandler"][0][0] | 1
    c.check(default != tim6, f"TIM6_DAC_IRQHandler 0x{tim6:08x} is its own, not Default_Handler 0x{default:08x}")
    c.check(patch_vector_word(app, 16 + 54, default), "(a) word 70 patched")
    rc, fails, tail = image_check(tmp, "tim6", objects)
    broken(c, "(a) TIM6 vector to Default_Handler", rc, fails, tail, "joint-board-g474.elf",
           [re.escape(f"joint-board-g474.elf: vector word 70 is 0x{default:08x}, not TIM6_DAC_IRQHandler | 1 (0x{tim6:08x})")])

    # (b) The bootloader's initial SP above RAM (8-byte aligned: only the range is wrong).
    boot = os.path.join(copy_images(c, hal, tmp, "sp"), "joint-boot-g474.elf")
    sp = 0x2002_0000
    c.check(patch_vector_word(boot, 0, sp), "(b) word 0 patched")
    rc, fails, tail = image_check(tmp, "sp", objects)
    broken(c, "(b) initial SP outside RAM", rc, fails, tail, "joint-boot-g474.elf",
           [re.escape(f"joint-boot-g474.elf: initial SP 0x{sp:08x} not in RAM (..0x20017f00] or not 8-byte aligned")])

    # (c) The slot-1 image (linked at 0x08040200) where slot 0's (0x08004200) should be.
    d = copy_images(c, hal, tmp, "slot")
    for ext in (".elf", ".map"):
        shutil.copy(os.path.join(hal, "joint-board-g474-slot1" + ext), os.path.join(d, "joint-board-g474-slot0" + ext))
    rc, fails, tail = image_check(tmp, "slot", objects)
    broken(c, "(c) slot 1's image as slot 0's", rc, fails, tail, "joint-board-g474-slot0.elf",
           [re.escape("joint-board-g474-slot0.elf: .isr_vector at 0x08040200, not the link address 0x08004200"),
            r"joint-board-g474-slot0\.elf: \.isr_vector loaded at 0x08040200\.\.0x[0-9a-f]{8}, outside 0x08004200\.\.0x08014000",
            r"joint-board-g474-slot0\.elf: \.text loaded at 0x0804[0-9a-f]{4}\.\.0x[0-9a-f]{8}, outside 0x08004200\.\.0x08014000"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--g474-build", required=True, help="the g474 cross build (build/g474)")
    a = ap.parse_args()
    c = Checks()
    with tempfile.TemporaryDirectory(prefix="checkers-selftest-") as tmp:
        stack_defects(c, tmp)
        stack_clean(c, tmp)
        images(c, a.g474_build, tmp)
    c.finish()


if __name__ == "__main__":
    main()
