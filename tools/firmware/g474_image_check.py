#!/usr/bin/env python3
"""The STM32G474 images' checks as JSON: the four images of the g474 build (the standalone
application, the two slot images, the bootloader) against their budgets and the memory map.

Per image: flash (text + data of arm-none-eabi-size) and the sections' extents (objdump -h),
static RAM (data + bss, the reserved stack included), the stack's static worst case over the call
graph (stack_static.py: the thread + each preemption level's handler + an exception frame), the
heap and exception symbols (m4_budget.FORBIDDEN), and the memory map of RM0440 and
include/flex/hal/stm32g474/memory_map.hpp: the vector table (.isr_vector, 16 system words + 102
interrupts) at the link address, a multiple of 512 (VTOR: 118 entries rounded up to 128 words,
ARMv7-M B3.2.5); word 0 (the initial SP) in RAM and 8-byte aligned; word 1 Reset_Handler | 1;
the runtime's interrupts (FDCAN1 line 0 at 21, line 1 at 22, TIM6_DACUNDER at 54) their handlers
in the application and Default_Handler in the bootloader, whose SysTick (word 15) is its own;
every other word as startup.cpp builds it. Every loaded section in flash, inside the image's
region (the bootloader's 16 KiB; a slot's 64 KiB from its body, after the 512-byte header) and
off the records (key page, boot record, configuration); every RAM section below the handover.

  g474_image_check.py --dir build/g474/hal [--objects build/g474] [--check]
--objects: where the .ci files are (default: the parent of --dir). --check fails (exit 1) on any
goal missed: flash 32 KiB (application) / 16 KiB (bootloader), static RAM 16 KiB, the stack's
worst case 2 KiB and bounded (no recursion, indirect call or dynamic frame), a forbidden symbol,
or a memory-map fact."""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "tests", "support"))
from checks import Checks  # noqa: E402
from m4_budget import FORBIDDEN  # noqa: E402
from stack_static import sections, symbols, words_at, worst_stack  # noqa: E402

KIB = 1024
FLASH = (0x0800_0000, 0x0808_0000)  # 512 KiB, two banks (RM0440 3.3.1, DBANK = 1)
RAM = (0x2000_0000, 0x2001_7F00)    # SRAM1 + SRAM2 below the handover pair (kHandoverAddress)
RECORDS = {"key page": (0x0807_C000, 0x0807_C800), "boot record": (0x0807_D000, 0x0807_F000),
           "configuration": (0x0807_F000, 0x0808_0000)}
# image: (link address = its vector table, the flash it may use, application or bootloader)
IMAGES = {
    "joint-board-g474.elf": (0x0800_0000, (0x0800_0000, 0x0807_C000), "application"),
    "joint-board-g474-slot0.elf": (0x0800_4200, (0x0800_4200, 0x0801_4000), "application"),
    "joint-board-g474-slot1.elf": (0x0804_0200, (0x0804_0200, 0x0805_0000), "application"),
    "joint-boot-g474.elf": (0x0800_0000, (0x0800_0000, 0x0800_4000), "bootloader"),
}
GOALS = {"application": {"flash_bytes": 32 * KIB, "ram_static_bytes": 16 * KIB, "stack_worst_bytes": 2 * KIB},
         "bootloader": {"flash_bytes": 16 * KIB, "ram_static_bytes": 16 * KIB, "stack_worst_bytes": 2 * KIB}}
VECTOR_WORDS = 16 + 102
RUNTIME_IRQS = {21: "FDCAN1_IT0_IRQHandler", 22: "FDCAN1_IT1_IRQHandler", 54: "TIM6_DAC_IRQHandler"}


def run(cmd):
    return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout


def inside(lo, hi, region):
    return region[0] <= lo and hi <= region[1]


def expected_vectors(kind, addr):
    """Words 1..117 as startup.cpp's make_handlers() sets them (0: a reserved position)."""
    words = {1: "Reset_Handler", 2: "NMI_Handler", 11: "Default_Handler", 12: "Default_Handler", 14: "Default_Handler",
             15: "SysTick_Handler"} | {k: "HardFault_Handler" for k in range(3, 7)}
    words |= {16 + n: (RUNTIME_IRQS[n] if kind == "application" and n in RUNTIME_IRQS else "Default_Handler") for n in range(102)}
    return {k: (addr(words[k]) | 1 if k in words else 0, words.get(k, "reserved")) for k in range(1, VECTOR_WORDS)}


def check_image(path, objects):
    """The figures of one image and its findings [(condition, what)]."""
    name = os.path.basename(path)
    link, region, kind = IMAGES[name]
    goals, found = GOALS[kind], []
    text, data, bss = map(int, run(["arm-none-eabi-size", path]).splitlines()[1].split()[:3])
    secs, syms = sections(path), symbols(path)
    names = {line.split()[-1] for line in run(["arm-none-eabi-nm", path]).splitlines() if line.strip()}
    addr = lambda s: syms[s][0][0] if s in syms else 0  # noqa: E731
    r = {"image": name, "kind": kind, "link_address": f"0x{link:08x}", "flash_bytes": text + data,
         "ram_static_bytes": data + bss, "stack_reserved_bytes": addr("__stack_top") - addr("__stack_bottom"), "sections": {}}
    # Placement: what is loaded (its load address) in flash and the region, what lives in RAM below the handover.
    for s, v in secs.items():
        if "ALLOC" not in v["flags"] or v["size"] == 0:
            continue
        lo = v["lma"] if "LOAD" in v["flags"] else v["vma"]
        r["sections"][s] = {"address": f"0x{v['vma']:08x}", "bytes": v["size"]} | ({"load_address": f"0x{lo:08x}"} if lo != v["vma"] else {})
        if "LOAD" in v["flags"]:
            found.append((inside(lo, lo + v["size"], FLASH) and inside(lo, lo + v["size"], region),
                          f"{name}: {s} loaded at 0x{lo:08x}..0x{lo + v['size']:08x}, outside 0x{region[0]:08x}..0x{region[1]:08x}"))
            for what, (a, b) in RECORDS.items():
                found.append((lo + v["size"] <= a or b <= lo, f"{name}: {s} overlaps the {what} (0x{a:08x})"))
        if "LOAD" not in v["flags"] or v["vma"] != v["lma"]:  # .data, .bss, .noinit, .stack
            found.append((inside(v["vma"], v["vma"] + v["size"], RAM), f"{name}: {s} at 0x{v['vma']:08x}+{v['size']} outside RAM "
                          f"0x{RAM[0]:08x}..0x{RAM[1]:08x}"))
    # The vector table.
    vt = secs.get(".isr_vector")
    found.append((vt is not None, f"{name}: no .isr_vector section"))
    words = words_at(path, secs, vt["vma"], vt["size"]) if vt else []
    sp = words[0] if words else 0
    r["vector_table"] = {"address": f"0x{vt['vma']:08x}" if vt else None, "words": len(words), "initial_sp": f"0x{sp:08x}",
                         "runtime_vectors": {RUNTIME_IRQS[n]: f"0x{words[16 + n]:08x}" for n in RUNTIME_IRQS if len(words) > 16 + n}}
    found.append((vt is not None and vt["vma"] == link, f"{name}: .isr_vector at {r['vector_table']['address']}, not the link address 0x{link:08x}"))
    found.append((link % 512 == 0, f"{name}: the vector table's address 0x{link:08x} is not a multiple of 512 (VTOR)"))
    found.append((len(words) == VECTOR_WORDS, f"{name}: the vector table has {len(words)} words, not {VECTOR_WORDS}"))
    found.append((RAM[0] < sp <= RAM[1] and sp % 8 == 0, f"{name}: initial SP 0x{sp:08x} not in RAM (..0x{RAM[1]:08x}] or not 8-byte aligned"))
    found.append((sp == addr("__stack_top"), f"{name}: initial SP 0x{sp:08x} is not __stack_top 0x{addr('__stack_top'):08x}"))
    for k, (want, handler) in expected_vectors(kind, addr).items():
        got = words[k] if k < len(words) else None
        found.append((got == want and (want == 0 or addr(handler) != 0), f"{name}: vector word {k} is "
                      f"{'missing' if got is None else f'0x{got:08x}'}, not {handler}{' | 1' if want else ''} (0x{want:08x})"))
    own = ["SysTick_Handler"] if kind == "bootloader" else list(RUNTIME_IRQS.values())
    for h in own:  # the image's own handler, not the weak alias of Default_Handler
        found.append((addr(h) != addr("Default_Handler"), f"{name}: {h} is Default_Handler (the runtime's handler is not linked)"))
    # The stack's static worst case.
    st = worst_stack([objects], path)
    r["stack"] = {"worst_bytes": st.get("total_bytes"), "indirect_calls_resolved": st["indirect_calls_resolved"],
                  "definition": st.get("total_definition"), "ci_files": st["ci_files"],
                  "roots": {k: v["worst_bytes"] for k, v in st["roots"].items()}, "unbounded": st["unbounded"]}
    found.append((st["ci_files"] > 0, f"{name}: no .ci file of its objects under {objects} (built without -fcallgraph-info=su?)"))
    found.append((st.get("total_bytes") is not None and st["total_bytes"] <= goals["stack_worst_bytes"],
                  f"{name}: the stack's static worst case {st.get('total_bytes')} bytes above its goal {goals['stack_worst_bytes']}"))
    found.append((st.get("total_bytes") is not None and st["total_bytes"] <= r["stack_reserved_bytes"],
                  f"{name}: the stack's static worst case {st.get('total_bytes')} above the reserved {r['stack_reserved_bytes']}"))
    found.append((st["bounded"], f"{name}: the stack is unbounded: {'; '.join(st['unbounded'])}"))
    # Budgets and what must not be linked.
    r["forbidden_symbols_linked"] = sorted({what for s, what in FORBIDDEN.items() if s in names})
    found.append((not r["forbidden_symbols_linked"], f"{name}: forbidden symbols linked: {r['forbidden_symbols_linked']}"))
    for k in ("flash_bytes", "ram_static_bytes"):
        found.append((r[k] <= goals[k], f"{name}: {k} {r[k]} above its goal {goals[k]}"))
    r["goals"] = goals
    r["failed"] = [what for ok, what in found if not ok]
    return r, found


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", required=True, help="the g474 build's hal dir (build/g474/hal)")
    ap.add_argument("--objects", help="where the .ci files are (default: the parent of --dir)")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    c = Checks()
    missing = [n for n in IMAGES if not os.path.exists(os.path.join(a.dir, n))]
    if missing:
        print(json.dumps({"error": f"no {', '.join(missing)} in {a.dir}: build the g474 preset"}))
        if a.check:
            c.check(False, f"images missing in {a.dir}: {missing}")
            c.finish()
        return 1
    objects = a.objects or os.path.dirname(os.path.abspath(a.dir))
    results, findings = [], []
    for n in IMAGES:
        r, found = check_image(os.path.join(a.dir, n), objects)
        results.append(r)
        findings += found
    print(json.dumps({"dir": a.dir, "images": results, "failed": [w for ok, w in findings if not ok]}, indent=1))
    if a.check:
        for ok, what in findings:
            c.check(ok, what)
        c.finish()
    return 0


if __name__ == "__main__":
    sys.exit(main())
