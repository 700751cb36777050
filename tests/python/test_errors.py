"""Bad input raises, with the message flexctl prints for the same input (after 'flexctl: error: ')."""
import numpy as np
import pytest

from conftest import LWR_URDF, cli_error


def test_a_missing_urdf(fj, tmp_path):
    missing = tmp_path / "none.urdf"
    message = cli_error("model", "--urdf", missing, "--q", "0")
    with pytest.raises(fj.InputError) as raised:
        fj.load_urdf(str(missing))
    assert str(raised.value) == message


def test_a_urdf_tip_that_is_not_there(fj):
    message = cli_error("model", "--urdf", LWR_URDF, "--tip", "no_such_link", "--q", "0,0,0,0,0,0,0")
    with pytest.raises(fj.InputError) as raised:
        fj.load_urdf(str(LWR_URDF), tip="no_such_link")
    assert str(raised.value) == message


def test_a_robot_file_and_an_override_the_checks_refuse(fj, tmp_path):
    bad = tmp_path / "robot.yaml"
    bad.write_text("robot:\n  name: x\n  urdf: nowhere.urdf\n")
    message = cli_error("design", "--config", bad)
    with pytest.raises(fj.InputError) as raised:
        fj.Robot(str(bad))
    assert str(raised.value) == message
    message = cli_error("design", "--set", "robot.node_rate_hz=-5")
    with pytest.raises(fj.InputError) as raised:
        fj.Robot(overrides=["robot.node_rate_hz=-5"])
    assert str(raised.value) == message


def test_a_design_that_breaks_a_condition(fj):
    override = "controller.link_stiffness_N_per_m=[1e9,5000,5000]"  # stiffer than the joint springs allow
    message = cli_error("design", "--set", override)
    with pytest.raises(fj.DesignError) as raised:
        fj.design_report(fj.Robot(overrides=[override]))
    assert str(raised.value) == message


def test_an_unknown_scenario_and_a_bad_scenario_file(fj, tmp_path):
    message = cli_error("sim", "--scenario", "no-such", "--out", tmp_path / "out", "--no-plots")
    with pytest.raises(fj.InputError) as raised:
        fj.run_scenario("no-such")
    assert str(raised.value) == message
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenario: impact\nseed: many\n")
    message = cli_error("sim", "--scenario", bad, "--out", tmp_path / "out2", "--no-plots")
    with pytest.raises(fj.InputError) as raised:
        fj.run_scenario(str(bad))
    assert str(raised.value) == message


def test_arrays_of_the_wrong_size_or_not_finite(fj):
    model = fj.Robot().model
    with pytest.raises(ValueError, match="q: 3 values for a model with 7 joints"):
        model.gravity(np.zeros(3))
    with pytest.raises(ValueError, match=r"qd\[1\] is inf, not a finite number"):
        model.coriolis(np.zeros(7), [0, np.inf, 0, 0, 0, 0, 0])
    with pytest.raises(ValueError, match="M is 6 x 7, not 7 x 7"):
        fj.cartesian_mass(np.zeros((6, 7)), np.ones(7), np.zeros((6, 7)))
    with pytest.raises(TypeError):
        model.gravity("seven")
    with pytest.raises(ValueError, match="joints: 0 joints, not 1 to 12"):
        fj.decode_candump("x.log", joints=0)
    with pytest.raises(ValueError, match="joints: 13 joints, not 1 to 12"):
        fj.signal_names(13)


def test_joint_counts_and_sizes_that_do_not_fit(fj):
    with pytest.raises(ValueError, match="13 joints, not 1 to 12"):
        fj.condition18_margin(np.ones(13), np.ones(13), np.eye(13))
    with pytest.raises(ValueError, match="0 joints, not 1 to 12"):
        fj.condition18_margin(np.ones(0), np.ones(0), np.eye(0))
    with pytest.raises(ValueError, match="link_stiffness: 3 values for a model with 4 joints"):
        fj.joint_stiffness_for_link_stiffness([1.0, 2.0, 3.0], [10.0, 20.0, 30.0, 40.0])
    with pytest.raises(ValueError, match="joint_stiffness: 6 values for a model with 7 joints"):
        fj.cartesian_stiffness_for_link_stiffness(np.eye(6), np.zeros((6, 7)), np.ones(6))
    with pytest.raises(ValueError, match="J: 13 joints"):
        fj.link_stiffness_of(np.eye(6), np.zeros((6, 13)), np.ones(13))
    with pytest.raises(ValueError, match="nullspace_damping is nan"):
        fj.joint_damping(np.zeros((6, 7)), np.eye(6), float("nan"))
