"""The simulator from Python: a scenario run as flexctl sim runs it (summary, every trace column,
the CAN log equal bit for bit), and the closed loop stepped from Python equal to the same steps
in C++ (step_reference.cpp), with the GIL released while it runs."""
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

from conftest import flexctl, same_bits


def read_csv(path):
    """trace.csv by column: float(text) is exact (the writer's shortest round-trip text)."""
    with open(path) as fh:
        names = fh.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in fh]
    return {n: np.array([r[i] for r in rows]) for i, n in enumerate(names)}


@pytest.mark.parametrize("scenario,transport", [("free-motion", "can"), ("free-motion", "direct"), ("stiffness-probe", "")])
def test_a_scenario_equals_flexctl_sims_run(fj, tmp_path, scenario, transport):
    out = tmp_path / "run"
    args = ["sim", "--scenario", scenario, "--out", out, "--no-plots"] + (["--transport", transport] if transport else [])
    flexctl(*args)
    result = fj.run_scenario(scenario, transport=transport)
    with open(out / "summary.json") as fh:
        assert result["summary"] == json.load(fh)
    for name, run in result["runs"].items():
        folder = out / ("runs/" + name if name else "")
        ref = read_csv(folder / "trace.csv")
        assert sorted(run["trace"]) == sorted(ref)
        for column, values in ref.items():
            assert same_bits(run["trace"][column], values), (name, column)
        if (folder / "can.log").exists():
            assert run["can_log"] == (folder / "can.log").read_text()
        else:
            assert run["can_log"] == ""
    assert result["trace"] is result["runs"][next(iter(result["runs"]))]["trace"]


def test_the_scenario_list_is_flexctls(fj):
    listed = flexctl("sim", "--list").stdout.splitlines()
    assert [f"{s['name']}: {s['description']}" for s in fj.scenarios()] == listed


def protocol(fj):
    robot = fj.Robot()
    c = robot.controller()
    report = fj.design_report(robot)
    return robot, {
        "duration_s": 1.5,
        "steps": [100, 250, 300, 250],
        "target": list(c["desired_position_m"] + np.array([0.02, -0.01, 0.01])),
        "orientation_wxyz": list(c["desired_orientation_wxyz"]),
        "link_stiffness": (0.5 * np.array(report["requested_link_stiffness"])).tolist(),
        "damping_ratio": [0.7] * 6,
        "wrench": [0.0, 0.0, -5.0, 0.0, 0.0, 0.5],
    }


def test_stepping_from_python_equals_the_same_steps_in_cpp(fj):
    robot, p = protocol(fj)
    ref = json.loads(subprocess.run([os.environ["STEP_REFERENCE"]], input=json.dumps(p), capture_output=True, text=True,
                                    check=True).stdout)
    sim = fj.Simulation(robot, duration_s=p["duration_s"])
    a, b, c, d = p["steps"]
    assert sim.step(a)
    sim.set_target(p["target"], p["orientation_wxyz"])
    assert sim.step(b)
    sim.set_link_stiffness(np.array(p["link_stiffness"]))
    sim.set_damping_ratio(p["damping_ratio"])
    assert sim.step(c)
    sim.set_tip_wrench(p["wrench"])
    assert sim.step(d)
    s = sim.state()
    for key in ("t_s", "theta_rad", "q_rad", "tip", "tip_wrench", "u_Nm", "tip_error_m"):
        assert same_bits(s[key], ref[key]), key
    assert s["cycle"] == ref["cycle"] and sim.result()["stiffness_changes_taken"] == ref["changes_taken"]
    assert s["running"] and sim.result()["started"]
    # the tip followed the target's 2 cm step in x (to within the give of the halved stiffness under the push)
    start_x = p["target"][0] - 0.02
    assert s["tip"][0, 3] - start_x > 0.015 and abs(s["tip"][0, 3] - p["target"][0]) < 5e-3


def test_the_run_ends_at_its_duration_and_every_joint_is_disabled(fj):
    sim = fj.Simulation(fj.Robot(), duration_s=0.05)
    while sim.step(10):
        pass
    r = sim.result()
    assert r["started"] and r["completed"] and r["reason"] == "" and r["cycles"] == 50
    assert not sim.step() and not sim.state()["running"]


def test_the_gil_is_released_while_the_loop_runs(fj):
    """Python runs beside the C++ loop only if the loop let go of the GIL: the main thread's
    clock readings fall inside the step, spread over it (held, they would all come after)."""
    sim = fj.Simulation(fj.Robot(), duration_s=10.0)
    span = {}

    def run():
        span["start"] = time.perf_counter()
        sim.step(3000)
        span["end"] = time.perf_counter()

    worker = threading.Thread(target=run)
    readings = []
    worker.start()
    while worker.is_alive():
        readings.append(time.perf_counter())
    worker.join()
    inside = [t for t in readings if span["start"] < t < span["end"]]
    assert span["end"] - span["start"] > 0.05  # long enough to see
    assert len(inside) > 1000 and inside[-1] - inside[0] > 0.5 * (span["end"] - span["start"]), (len(inside), span)


def test_bad_changes_raise_and_change_nothing(fj):
    sim = fj.Simulation(fj.Robot(), duration_s=1.0)
    sim.step(20)
    with pytest.raises(ValueError, match="link_stiffness is 3 x 3, not 6 x 6"):
        sim.set_link_stiffness(np.eye(3))
    with pytest.raises(ValueError, match=r"damping_ratio\[2\] is nan"):
        sim.set_damping_ratio([1, 1, float("nan"), 1, 1, 1])
    with pytest.raises(fj.DesignError):
        sim.set_link_stiffness(-np.eye(6))
    with pytest.raises(ValueError, match="cycles: -1"):
        sim.step(-1)
    with pytest.raises(ValueError, match="position: 2 values, not 3"):
        sim.set_target([0.1, 0.2], [1, 0, 0, 0])
    with pytest.raises(ValueError, match="orientation_wxyz: 3 values, not 4"):
        sim.set_target([0.1, 0.2, 0.3], [1, 0, 0])
    assert sim.step(10) and sim.result()["stiffness_changes_taken"] == 0
    for duration in (float("inf"), float("nan"), -1.0):
        with pytest.raises(ValueError, match="duration_s is"):
            fj.Simulation(fj.Robot(), duration_s=duration)
    with pytest.raises(ValueError, match="transport 'wire': can or direct"):
        fj.run_scenario("impact", transport="wire")
