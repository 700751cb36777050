#!/usr/bin/env python3
"""flexctl image as a user runs it: a robot key (mode 0600), a signed image whose tag OpenSSL
(Python's hmac) confirms, and every bad image refused by name with exit 1: unsigned, another
robot's key, another board, truncated, one bit flipped in the body and in the header; bad keys,
versions and hardware names give a message and write nothing.

  test_image_cli.py FLEXCTL"""
import hashlib
import hmac
import os
import stat
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

FLEXCTL = sys.argv[1]
c = Checks()


def flexctl(*args):
    return subprocess.run([FLEXCTL, "image", *args], capture_output=True, text=True)


def key_bytes(path):
    line = [l.split("#")[0].strip() for l in open(path) if l.split("#")[0].strip()][0]
    return bytes.fromhex(line)


with tempfile.TemporaryDirectory() as d:
    key, other, body = os.path.join(d, "robot.key"), os.path.join(d, "other.key"), os.path.join(d, "app.bin")
    signed = os.path.join(d, "app.img")
    # A body linked for the MPS2's slot 1 (body at 0x00020100): its stack, its reset handler, then code.
    with open(body, "wb") as f:
        f.write(struct.pack("<II", 0x20001000, 0x00020301) + bytes((i * 37 + 11) & 0xFF for i in range(5000 - 8)))
    c.check(flexctl("keygen", "--out", key).returncode == 0, "keygen")
    c.check(flexctl("keygen", "--out", other).returncode == 0, "keygen (another robot)")
    c.check(stat.S_IMODE(os.stat(key).st_mode) == 0o600, f"the key is readable by its owner only: {oct(os.stat(key).st_mode)}")
    c.check(len(key_bytes(key)) == 32 and key_bytes(key) != key_bytes(other), "32 random bytes per key")
    # The key page a debugger programs at commissioning: length (u32 LE), key, the rest erased.
    page = os.path.join(d, "key-page.bin")
    r = flexctl("key-page", "--key", key, "--out", page)
    data = open(page, "rb").read() if r.returncode == 0 else b""
    c.check(len(data) == 2048 and struct.unpack_from("<I", data)[0] == 32 and data[4:36] == key_bytes(key) and set(data[36:]) == {0xFF},
            f"key-page: the length, the key, 0xFF after it: {r.stderr}")
    c.check(r.returncode == 0 and stat.S_IMODE(os.stat(page).st_mode) == 0o600, "the key page is readable by its owner only")
    joint_page = os.path.join(d, "key-page-5.bin")
    r = flexctl("key-page", "--key", key, "--joint", "5", "--out", joint_page)
    data = open(joint_page, "rb").read() if r.returncode == 0 else b""
    c.check(len(data) == 2048 and data[4:36] == key_bytes(key) and struct.unpack_from("<I", data, 2044)[0] == 5 and set(data[36:2044]) == {0xFF},
            f"key-page --joint 5: the joint number in the page's last word: {r.stderr}")
    r = flexctl("key-page", "--key", key, "--joint", "8", "--out", os.path.join(d, "never.bin"))
    c.check(r.returncode != 0 and not os.path.exists(os.path.join(d, "never.bin")), f"key-page --joint 8 refused: {r.stderr}")
    r = flexctl("key-page", "--key", key, "--out", key)
    c.check(r.returncode != 0 and "is the same file as --key" in r.stderr and key_bytes(key), f"key-page over its key refused: {r.stderr}")
    r = flexctl("sign", "--image", body, "--key", key, "--hardware", "mps2-an386", "--version", "1.4.7", "--build-id", "0x1234abcd",
                "--out", signed)
    c.check(r.returncode == 0 and "version 1.4.7, build 1234abcd, body 5000 bytes" in r.stdout, f"sign: {r.stdout} {r.stderr}")
    image = open(signed, "rb").read()
    magic, fmt, header_bytes, hardware, version, length, crc, build = struct.unpack_from("<IHHIIIII", image)
    c.check((magic, fmt, header_bytes, hardware, length, build) == (0x4D494A46, 1, 64, 1, 5000, 0x1234ABCD), "the header's fields")
    c.check(struct.unpack_from("<I", image, 28)[0] == 0x00020100 and "linked for slot 1 (0x20100)" in r.stdout,
            f"the link address: slot 1's body, from the reset vector: {r.stdout}")
    c.check(version == (1 << 24 | 4 << 16 | 7), "the version field")
    tag = hmac.new(key_bytes(key), image[:32] + image[64:], hashlib.sha256).digest()
    c.check(image[32:64] == tag, "the tag is HMAC-SHA256 (OpenSSL) of the header's first 32 bytes and the body")
    r = flexctl("check", "--image", signed, "--key", key, "--hardware", "mps2-an386")
    c.check(r.returncode == 0 and "accepted" in r.stderr, f"check: {r.stderr}")

    def refused(name, data, expect, key_path=key, hardware="mps2-an386"):
        path = os.path.join(d, name)
        with open(path, "wb") as f:
            f.write(data)
        r = flexctl("check", "--image", path, "--key", key_path, "--hardware", hardware)
        c.check(r.returncode == 1 and expect in r.stderr, f"{name}: exit {r.returncode}, {r.stderr.strip()!r}, expected {expect!r}")

    refused("unsigned.img", image[:32] + bytes(32) + image[64:], "not signed")
    refused("other-key.img", image, "does not verify with this robot's key", key_path=other)
    refused("other-board.img", image, "built for another board", hardware="stm32g474")
    refused("truncated.img", image[:-1], "truncated")
    refused("header-only.img", image[:40], "truncated")
    refused("body.img", open(body, "rb").read(), "not a joint-board image")
    flipped = bytearray(image)
    flipped[64 + 2500] ^= 0x04
    refused("flipped-body.img", bytes(flipped), "does not match its CRC")
    flipped = bytearray(image)
    flipped[13] ^= 0x01  # the version: only the tag can tell
    refused("flipped-version.img", bytes(flipped), "does not verify")

    # Bad input: a message, exit non-zero, nothing written.
    def bad(args, expect, out):
        r = flexctl(*args)
        c.check(r.returncode != 0 and expect in r.stderr and not os.path.exists(out), f"{args}: {r.returncode} {r.stderr.strip()!r}")

    out = os.path.join(d, "never.img")
    short = os.path.join(d, "short.key")
    with open(short, "w") as f:
        f.write("00112233\n")
    odd = os.path.join(d, "odd.key")
    with open(odd, "w") as f:
        f.write("# a comment\n" + "a" * 33 + "\n")
    sign = ["sign", "--image", body, "--hardware", "mps2-an386", "--version", "1.0.0", "--out", out]
    bad(sign + ["--key", short], "a key of 4 bytes: 16 to 64 are accepted", out)
    bad(sign + ["--key", odd], "odd.key:2: an odd number of hex digits", out)
    bad(sign + ["--key", os.path.join(d, "missing.key")], "cannot be read", out)
    bad(["sign", "--image", body, "--key", key, "--hardware", "esp32", "--version", "1.0.0", "--out", out],
        "unknown hardware 'esp32': mps2-an386, stm32g474 or virtual", out)
    bad(["sign", "--image", body, "--key", key, "--hardware", "mps2-an386", "--version", "1.0", "--out", out], "MAJOR.MINOR.PATCH", out)
    bad(["sign", "--image", signed, "--key", key, "--hardware", "mps2-an386", "--version", "1.0.0", "--out", out],
        "is already an image", out)
    standalone = os.path.join(d, "standalone.bin")  # linked at 0 (joint-board-mps2.bin): no slot runs it
    with open(standalone, "wb") as f:
        f.write(struct.pack("<II", 0x20001000, 0x00000201) + bytes(100))
    bad(["sign", "--image", standalone, "--key", key, "--hardware", "mps2-an386", "--version", "1.0.0", "--out", out],
        "its reset handler (0x00000200) is in neither slot of a mps2-an386 board", out)
    bad(["sign", "--image", body, "--key", key, "--hardware", "stm32g474", "--version", "1.0.0", "--out", out],
        "is in neither slot of a stm32g474 board", out)
    bad(["sign", "--image", body, "--key", key, "--hardware", "mps2-an386", "--version", "1.0.0", "--out", body],
        "is the same file as --image", os.path.join(d, "nothing"))

sys.exit(c.finish())
