#!/usr/bin/env python3
"""The bootloader image on the Cortex-M4 under QEMU (joint-boot-mps2.elf at 0x00000000): the
robot's key provisioned into its key page and a saved configuration into the configuration's
pages (QEMU's loader device, as a debugger would at commissioning); the application linked for
slot 1 (joint-board-mps2-slot1.bin), signed by `flexctl image sign`; the bus a flasher drives
(boot_vector frames) on the board's CAN port. The bootloader takes the image into slot 1,
verifies it, starts it (VTOR relocated to the slot's body), and the application reports its
version, its vector table and the configuration, which the update kept. A one-bit-flipped image,
one signed with another robot's key, and any image on a board without a key are refused by
name and nothing starts; a board with no image stays in its bootloader.

  bootloader_qemu.py --boot joint-boot-mps2.elf --app-bin joint-board-mps2-slot1.bin \\
                     --app-bin0 joint-board-mps2-slot0.bin --flexctl FLEXCTL --boot-vector BOOT_VECTOR

Then a session of two updates: the second begun while the first image runs, the application
resetting into its bootloader for it, the image linked for slot 0 started from there, each image
confirming itself."""
import argparse
import json
import os
import re
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

KEY_ADDRESS, CONFIG_ADDRESS = 0x003FD800, 0x003FF000  # hal/mps2_an386/include/flex/hal/mps2_an386/flash_map.hpp
SLOT1_VECTORS = 0x00020100
BAD_CRC, BAD_TAG = 5, 7  # boot::ImageCheck


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--boot", required=True)
    ap.add_argument("--app-bin", required=True, help="the application linked for slot 1")
    ap.add_argument("--app-bin0", required=True, help="the application linked for slot 0")
    ap.add_argument("--flexctl", required=True)
    ap.add_argument("--boot-vector", required=True)
    a = ap.parse_args()
    c = Checks()
    version = re.search(r"flexctl (\d+)\.(\d+)\.(\d+)", subprocess.run([a.flexctl, "--version"], capture_output=True, text=True).stdout)
    major, minor, patch = (int(v) for v in version.groups())
    version_text, version_number = f"{major}.{minor}.{patch}", major << 24 | minor << 16 | patch
    with tempfile.TemporaryDirectory() as d:
        def path(name):
            return os.path.join(d, name)

        def run(*args, **kw):
            return subprocess.run([*args], capture_output=True, text=True, check=True, **kw)

        run(a.flexctl, "image", "keygen", "--out", path("robot.key"))
        run(a.flexctl, "image", "keygen", "--out", path("other.key"))
        key = bytes.fromhex("".join(l.split("#")[0].strip() for l in open(path("robot.key"))))
        with open(path("key.page"), "wb") as f:
            f.write(struct.pack("<I", len(key)) + key)
        config_crc = int(run(a.boot_vector, "config", "7777.5", path("config.pages")).stdout.strip(), 16)

        def sign(name, key_file, body=a.app_bin, version=version_text):
            run(a.flexctl, "image", "sign", "--image", body, "--key", key_file, "--hardware", "mps2-an386",
                "--version", version, "--build-id", "0x1234", "--out", path(name))
            return path(name)
        good = sign("good.img", path("robot.key"))
        other = sign("other.img", path("other.key"))
        flipped = path("flipped.img")
        data = bytearray(open(good, "rb").read())
        data[64 + len(data) // 2] ^= 0x04  # one bit of the body
        open(flipped, "wb").write(data)

        def boot(image, provision_key=True, name="run", second=None):
            frames = path(name + ".frames")
            if image is None:
                open(frames, "wb").close()
            elif second is not None:
                run(a.boot_vector, "session", image, second, frames, "1")
            else:
                run(a.boot_vector, "frames", image, frames, "1")
            loaders = ["-device", f"loader,file={path('config.pages')},addr={CONFIG_ADDRESS:#x}"]
            if provision_key:
                loaders += ["-device", f"loader,file={path('key.page')},addr={KEY_ADDRESS:#x}"]
            p = subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none", "-serial", "none",
                                "-semihosting-config", "enable=on,target=native", "-icount", "shift=5", "-kernel", a.boot,
                                *loaders, "-append", f"boot {frames} {path(name + '.status')} 1"],
                               capture_output=True, text=True, timeout=300)
            lines = [json.loads(l) for l in (p.stdout + "\n" + p.stderr).splitlines() if l.startswith("{")]
            print(f"{name}: exit {p.returncode}", *[json.dumps(l) for l in lines], sep="\n  ")
            if second is not None:
                return p.returncode, lines
            by_mode = {}
            for l in lines:
                by_mode.setdefault(l.get("mode"), l)  # the first of each
            return p.returncode, by_mode.get("bootloader", {}), by_mode.get("application")

        rc, bl, app = boot(good, name="good")
        c.check(rc == 0 and bl.get("what") == "started the verified image" and bl.get("phase") == "verified",
                f"a signed image taken, verified and started: exit {rc}, {bl}")
        c.check(bl.get("slot") == 1 and bl.get("vectors") == SLOT1_VECTORS and bl.get("version") == version_number,
                f"into slot 1, its body at {SLOT1_VECTORS:#x}: {bl}")
        c.check(app is not None and app.get("vectors") == SLOT1_VECTORS, f"the application runs with its vector table relocated: {app}")
        c.check(app is not None and app.get("firmware_version") == version_number, f"and reports its version {version_text}: {app}")
        c.check(app is not None and app.get("config_found") == 1 and app.get("config_crc") == config_crc,
                f"the configuration saved before the update is still there (CRC {config_crc:#010x}): {app}")
        c.check(os.path.getsize(path("good.status")) > 0, "the bootloader answered on the bus")

        for name, image, provision, detail, text in [
                ("flipped", flipped, True, BAD_CRC, "a one-bit-flipped image"),
                ("other-key", other, True, BAD_TAG, "an image signed with another robot's key"),
                ("no-key", good, False, BAD_TAG, "any image on a board without a provisioned key")]:
            rc, bl, app = boot(image, provision, name)
            c.check(rc == 1 and bl.get("phase") == "refused" and bl.get("detail") == detail and app is None,
                    f"{text}: refused (detail {detail}), nothing started: exit {rc}, {bl}")
        # A second update begun while the first image runs: the application takes the begin (motor
        # off, brake on), resets into its bootloader, which stays for the update, writes the image
        # linked for slot 0 (the slot that does not run), and starts it; each image confirms
        # itself after 100 ms without a fault.
        second = sign("second.img", path("robot.key"), a.app_bin0, f"{major}.{minor + 1}.0")
        rc, lines = boot(good, name="session", second=second)
        what = [(l.get("mode"), l.get("what")) for l in lines]
        expected = [("bootloader", "started the verified image"), ("application", None), ("application", "confirmed"),
                    ("application", "begin: to the bootloader"), ("bootloader", "started the verified image"),
                    ("application", None), ("application", "confirmed"), ("application", "bus ended")]
        c.check(rc == 0 and what == expected, f"the session, in order: exit {rc}, {what}")
        apps = [l for l in lines if l.get("mode") == "application" and "firmware_version" in l]
        boots = [l for l in lines if l.get("mode") == "bootloader"]
        c.check(len(apps) == 2 and apps[0].get("vectors") == SLOT1_VECTORS and apps[1].get("vectors") == SLOT1_VECTORS - 0x10000,
                f"the first image ran from slot 1, the second from slot 0: {[l.get('vectors') for l in apps]}")
        c.check(len(apps) == 2 and apps[1].get("firmware_version") == version_number + (1 << 16),
                f"the second reports its own version ({major}.{minor + 1}.0, from its header): {[l.get('firmware_version') for l in apps]}")
        c.check(len(boots) == 2 and boots[1].get("stay") == 1 and boots[1].get("reverted") == 0,
                f"the bootloader stayed for the update the application handed it: {boots[1:]}")
        c.check(len(apps) == 2 and apps[0].get("config_crc") == apps[1].get("config_crc") == config_crc,
                "the configuration is the same before and after the second update")

        rc, bl, app = boot(None, name="empty")
        c.check(rc == 1 and bl.get("what") == "no image to start: staying in control" and app is None,
                f"a board with no image stays in its bootloader: {bl}")
    return c.finish()


if __name__ == "__main__":
    sys.exit(main())
