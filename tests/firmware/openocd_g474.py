#!/usr/bin/env python3
"""OpenOCD and the NUCLEO-G474RE without a probe: hal/stm32g474/openocd.cfg parsed by the real
OpenOCD (the ST-LINK interface, OpenOCD's own target/stm32g4x.cfg: the target and its flash bank
at 0x08000000 with the stm32l4x driver), its procedures there, the addresses it programs equal to
memory_map.hpp's, and the g474 build's flash target (--target flash-g474) run as ninja would run
it, with OpenOCD's init, reset and program replaced by stand-ins that print their arguments (no
probe): the file it programs exists, at the address it should.

  openocd_g474.py --cfg hal/stm32g474/openocd.cfg --memory-map hal/stm32g474/include/.../memory_map.hpp
                  --build build/g474
"""
import argparse
import os
import re
import shlex
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

# Stand-ins for the commands that need a probe: each says what it was asked.
STUBS = ('proc init {} {echo "stub: init"}; '
         'proc reset {args} {echo "stub: reset $args"}; '
         'proc program {args} {echo "stub: program $args"}')


def openocd(cfg, *commands):
    cmd = ["openocd", "-f", cfg]
    for c in commands:
        cmd += ["-c", c]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    return r.returncode, r.stdout + r.stderr


# memory_map.hpp's flash base is flash_registers.hpp's (RM0440 Table 7): the one fact taken as given here.
KNOWN = {"kFlashBase": 0x08000000}


def constant(header, name):
    """A constant of memory_map.hpp: a hex literal with digit separators, or a sum of named ones."""
    if name in KNOWN:
        return KNOWN[name]
    text = open(header).read()
    m = re.search(r"\b" + name + r"\s*=\s*([^;]+);", text)
    expr = m.group(1).replace("'", "") if m else ""
    expr = re.sub(r"(\d+)\s*\*\s*1024", lambda x: str(int(x.group(1)) * 1024), expr)
    names = {}
    for n in re.findall(r"\bk[A-Z]\w*", expr):
        if n not in names:
            names[n] = constant(header, n)
    return eval(expr, {}, names)  # noqa: S307 (the project's own header)


def programs(out):
    """What the stand-in program was asked: (file, address or None) in order."""
    return [(f, int(x, 16) if x else None) for f, x in re.findall(r"stub: program (\S+)(?: (0x[0-9A-Fa-f]+))? verify", out)]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--cfg", required=True)
    p.add_argument("--memory-map", required=True)
    p.add_argument("--build", required=True, help="the g474 build folder (for its flash-g474 target)")
    a = p.parse_args()
    c = Checks()

    rc, out = openocd(a.cfg, 'echo "banks: [flash list]"', 'echo "targets: [target names]"',
                      'echo "procs: [lsort [info procs flex_*]]"', 'echo "slot0: $FLEX_SLOT0 key: $FLEX_KEY_PAGE"', "shutdown")
    c.check(rc == 0, f"OpenOCD parses the configuration: exit {rc}: {out[-400:]}")
    banks = re.search(r"banks: (.*)", out)
    c.check(banks and "driver stm32l4x base 134217728" in banks.group(1), f"the flash bank: stm32l4x at 0x08000000: {banks and banks.group(1)}")
    c.check("targets: stm32g474.cpu" in out, "the target stm32g474.cpu")
    procs = re.search(r"procs: (.*)", out)
    c.check(procs and procs.group(1).split() == ["flex_flash_app", "flex_flash_g474", "flex_provision_key", "flex_write"],
            f"the procedures: {procs and procs.group(1)}")
    addresses = re.search(r"slot0: (0x[0-9A-Fa-f]+) key: (0x[0-9A-Fa-f]+)", out)
    slot0 = constant(a.memory_map, "kFlashBase") + constant(a.memory_map, "kBootloaderBytes")
    key = constant(a.memory_map, "kKeyAddress")
    c.check(addresses and int(addresses.group(1), 16) == slot0 and int(addresses.group(2), 16) == key,
            f"slot 0 at {slot0:#x} and the key page at {key:#x}, as memory_map.hpp: {addresses and addresses.groups()}")

    # The procedures with the probe's commands stubbed: what each would program where.
    boot = os.path.join(a.build, "hal", "joint-boot-g474.elf")
    rc, out = openocd(a.cfg, STUBS, f"flex_flash_g474 {boot} signed.fjim", "shutdown")
    c.check(rc == 0 and programs(out) == [(boot, None), ("signed.fjim", slot0)] and out.rstrip().splitlines()[-2] == "stub: reset run",
            f"flex_flash_g474: the bootloader, then the image at slot 0, then run: {programs(out)}")
    rc, out = openocd(a.cfg, STUBS, "flex_provision_key page.bin", "shutdown")
    c.check(rc == 0 and programs(out) == [("page.bin", key)], f"flex_provision_key at the key page: {programs(out)}")

    # The build's flash-g474 target: its command from ninja, the stubs put in front of its -c.
    r = subprocess.run(["ninja", "-C", a.build, "-t", "commands", "flash-g474"], capture_output=True, text=True)
    line = r.stdout.strip().splitlines()[-1] if r.returncode == 0 and r.stdout.strip() else ""
    c.check("openocd" in line, f"the flash-g474 target's command: {line or r.stderr}")
    if "openocd" in line:
        argv = shlex.split(line.split("&&", 1)[1] if "&&" in line else line)
        i = argv.index("-f") + 2
        argv[i:i] = ["-c", STUBS]
        r = subprocess.run(argv + ["-c", "shutdown"], capture_output=True, text=True, timeout=60)
        programmed = [f for f, _ in programs(r.stdout + r.stderr)]
        c.check(r.returncode == 0 and programmed and all(os.path.exists(f) for f in programmed),
                f"flash-g474 parsed, the files it programs exist: {programmed} {r.stderr[-300:]}")
    sys.exit(c.finish())


if __name__ == "__main__":
    main()
