#!/usr/bin/env python3
"""flexctl flash --simulate as a user runs it: 7 simulated boards take a signed 32 KiB image within
the issue's 2 s end to end (CAN FD 1 / 5 Mbit/s, the G4's flash times), with the bus and flash
times reported; an image signed with another robot's key and one for another board are refused by
name on every board, exit 1; the command line of an update on a bus refused without one.

  test_flash_cli.py FLEXCTL"""
import json
import os
import struct
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from checks import Checks  # noqa: E402

FLEXCTL = sys.argv[1]
c = Checks()


def flexctl(*args):
    return subprocess.run([FLEXCTL, *args], capture_output=True, text=True)


with tempfile.TemporaryDirectory() as d:
    key, other, body, image = (os.path.join(d, n) for n in ("robot.key", "other.key", "app.bin", "app.img"))
    with open(body, "wb") as f:  # a body linked for the G474's slot 1: its stack, its reset handler, then code
        f.write(struct.pack("<II", 0x20001000, 0x08040301) + os.urandom(32 * 1024 - 64 - 8))
    flexctl("image", "keygen", "--out", key)
    flexctl("image", "keygen", "--out", other)
    r = flexctl("image", "sign", "--image", body, "--key", key, "--hardware", "stm32g474", "--version", "0.2.0", "--out", image)
    c.check(r.returncode == 0, f"image sign: {r.stderr}")
    r = flexctl("flash", "--simulate", "7", "--image", image, "--key", key)
    c.check(r.returncode == 0, f"flash --simulate 7 exits 0: {r.stderr}")
    out = json.loads(r.stdout) if r.returncode == 0 else {}
    c.check(out.get("all_ok") is True and len(out.get("boards", [])) == 7, f"every board verified: {out.get('boards')}")
    c.check(out.get("image_bytes") == 32 * 1024, "the image is 32 KiB")
    c.check(0 < out.get("end_to_end_s", 99) <= 2.0, f"end to end within 2 s: {out.get('end_to_end_s')}")
    c.check(0 < out.get("bus_busy_s", 0) < out.get("end_to_end_s", 0), f"bus time reported: {out.get('bus_busy_s')}")
    c.check(0 < out.get("flash_busy_s", 0) < out.get("end_to_end_s", 0), f"flash time reported: {out.get('flash_busy_s')}")
    r = flexctl("flash", "--simulate", "7", "--image", image, "--key", key, "--classic")
    out = json.loads(r.stdout) if r.returncode == 0 else {}
    c.check(r.returncode == 0 and out.get("all_ok") is True and out.get("bus", {}).get("format") == "classic",
            f"flash --simulate 7 --classic: every board verified: {r.stderr}")
    c.check(0 < out.get("end_to_end_s", 99) <= 2.0, f"classic: end to end within 2 s: {out.get('end_to_end_s')}")
    c.check(out.get("bus_busy_s", 0) > out.get("flash_busy_s", 1), "classic: bus-bound (the bus busier than the flash)")
    for what, args, message in [
        ("another robot's key", ["--key", other], "the image's signature does not verify with this robot's key"),
        ("another board", ["--key", key, "--hardware", "mps2-an386"], "the image is built for another board"),
    ]:
        r = flexctl("flash", "--simulate", "7", "--image", image, *args)
        c.check(r.returncode == 1, f"{what}: exit 1")
        boards = json.loads(r.stdout)["boards"] if r.stdout else []
        c.check(len(boards) == 7 and all(b["message"] == f"joint {b['joint']}: {message}" for b in boards),
                f"{what}: refused by name on every board: {boards[:1]}")
    r = flexctl("flash", "--simulate", "7", "--image", body, "--key", key)
    c.check(r.returncode == 1 and "not a joint-board image" in r.stderr, f"a body without a header: {r.stderr}")
    # The command line of an update on a bus: where, and which boards.
    for args, message in [
        (["--image", image], "--iface (or --simulate N) is required"),
        (["--iface", "vcan0", "--image", image], "--joint N or --all is required"),
        (["--iface", "vcan0", "--image", image, "--joint", "2", "--all"], "excludes"),
        (["--iface", "vcan0", "--image", image, "--joint", "9"], "--joint"),
        (["--simulate", "7", "--image", image], "--key (with --simulate) is required"),
    ]:
        r = flexctl("flash", *args)
        c.check(r.returncode != 0 and message in r.stderr, f"flash {' '.join(args[:1])}...: {message}: {r.stderr.strip()}")
    r = flexctl("flash", "--iface", "nosuchcan0", "--image", image, "--all")
    c.check(r.returncode == 1 and "nosuchcan0" in r.stderr, f"an interface that does not exist is named: {r.stderr.strip()}")
c.finish()
