"""The Python example scripts as a user runs them."""
import json
import os
import pathlib
import subprocess
import sys

from conftest import REPO


def test_the_human_interaction_example_reproduces_the_figure(tmp_path):
    out = tmp_path / "force_position.png"
    done = subprocess.run([sys.executable, REPO / "examples" / "python" / "human_interaction.py", "--out", out],
                          capture_output=True, text=True, env=os.environ)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert pathlib.Path(report["figure"]) == out and out.stat().st_size > 20000
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for axis in "xy":
        r = report[axis]
        # numpy's least squares and the simulator's own fit of the same samples
        assert abs(r["slope_N_per_m"] - r["simulator_slope_N_per_m"]) <= 1e-6 * abs(r["simulator_slope_N_per_m"])
        # the paper's result: force against position follows the commanded link-side stiffness (the
        # straight line over the whole push also takes in the damping's and inertia's share: 769 N/m
        # for 800 in x on the default robot, within 5 %)
        assert abs(r["slope_N_per_m"] - r["commanded_N_per_m"]) <= 0.05 * r["commanded_N_per_m"], (axis, r)


def test_the_readmes_python_section_runs_as_written(tmp_path):
    text = (REPO / "README.md").read_text()
    section = text[text.index("## Use it from Python"):]
    block = section[section.index("```python\n") + len("```python\n"):]
    block = block[:block.index("```")]
    done = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, cwd=tmp_path, env=os.environ)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "can.log").stat().st_size > 0
