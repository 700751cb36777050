"""Shared by the Python module's tests: the flexctl binary of the same build (FLEXCTL), which
gives the C++ results the module must equal bit for bit, and the repository's data."""
import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
IIWA_CONFIG = REPO / "tests" / "data" / "iiwa14_robot.yaml"
IIWA_URDF = REPO / "tests" / "data" / "iiwa14.urdf"
LWR_URDF = REPO / "config" / "robots" / "lwr7" / "lwr7.urdf"


def flexctl_path():
    path = os.environ.get("FLEXCTL")
    if not path:
        raise RuntimeError("set FLEXCTL to the build's flexctl (ctest does)")
    return path


def flexctl(*args, check=True):
    """flexctl ARGS: its CompletedProcess (text)."""
    done = subprocess.run([flexctl_path(), *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"flexctl {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}")
    return done


def flexctl_json(*args):
    return json.loads(flexctl(*args).stdout)


def cli_error(*args):
    """The message flexctl prints for a refused input (after 'flexctl: error: '); it must fail."""
    done = flexctl(*args, check=False)
    assert done.returncode == 1, (done.returncode, done.stderr)
    lines = [line for line in done.stderr.splitlines() if line.startswith("flexctl: error: ")]
    assert len(lines) == 1, done.stderr
    return lines[0][len("flexctl: error: "):]


def numbers(values):
    """Numbers for flexctl's --q: repr() is the shortest text that reads back to the same double."""
    return ",".join(repr(float(v)) for v in values)


def same_bits(a, b):
    """a and b (arrays or nested lists) equal value for value, bit for bit (signed zeros too)."""
    import numpy as np

    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.uint64), b.view(np.uint64))


@pytest.fixture(scope="session")
def fj():
    import flexjoint

    return flexjoint
