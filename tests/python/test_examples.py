"""The Python example scripts as a user runs them."""
import json
import os
import pathlib
import subprocess
import sys

import pytest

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


def test_the_call_overhead_benchmark_prints_its_json():
    """The benchmark's output, not its timing (benchmarks print JSON; tests do not time)."""
    bench_model = os.environ.get("BENCH_MODEL")
    if not bench_model:
        pytest.skip("no bench_model in this build (FLEX_BUILD_BENCH=OFF)")
    done = subprocess.run([sys.executable, REPO / "bench" / "bench_python_calls.py", bench_model, "--seconds", "0.05"],
                          capture_output=True, text=True, env=os.environ)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    names = [a["name"] for a in report["algorithms"]]
    assert names == ["fk", "jacobian", "rnea", "crba", "gravity", "coriolis"]
    for a in report["algorithms"]:
        assert a["python_ns"] > 0 and a["calls_per_s"] > 0 and a["cpp_ns"] > 0 and "overhead_ns" in a
