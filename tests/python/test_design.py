"""The design from Python against flexctl design --json: the whole report equal, and each design
function, given the report's inputs, giving the report's numbers bit for bit."""
import numpy as np
import pytest

from conftest import IIWA_CONFIG, flexctl_json, same_bits

ROBOTS = [("", []), ("", ["controller.damping_design=factorization"]), (str(IIWA_CONFIG), [])]


def sets(overrides):
    return [a for o in overrides for a in ("--set", o)]


@pytest.mark.parametrize("config,overrides", ROBOTS)
def test_the_report_is_flexctl_designs(fj, config, overrides):
    robot = fj.Robot(config, overrides)
    args = ["design", "--json", *sets(overrides)] + (["--config", config] if config else [])
    assert fj.design_report(robot) == flexctl_json(*args)  # json numbers: exact doubles


@pytest.mark.parametrize("config,overrides", ROBOTS)
def test_each_function_gives_the_reports_numbers(fj, config, overrides):
    robot = fj.Robot(config, overrides)
    report = fj.design_report(robot)
    c = robot.controller()
    theta0 = robot.equilibrium_rad
    assert same_bits(theta0, report["equilibrium_rad"])
    model = robot.model
    J = model.jacobian(theta0)
    K = robot.joint_stiffness_Nm_per_rad
    requested = np.array(report["requested_link_stiffness"])
    Kx = fj.cartesian_stiffness_for_link_stiffness(requested, J, K)  # (27)
    assert same_bits(Kx, report["cartesian_stiffness_Kx"])
    assert same_bits(fj.link_stiffness_of(requested, J, K), report["predicted_link_stiffness_without_correction"])  # (26)
    lam = fj.cartesian_mass(model.mass_matrix(theta0), c["desired_motor_inertia"], J)
    assert same_bits(lam, report["cartesian_mass_Lambda"])
    xi = np.array(report["damping_ratio_commanded"])
    for name, d in report["designs"].items():
        Dx = fj.damping(lam, Kx, xi, design=name)  # (34), (35)
        assert same_bits(Dx, d["damping_Dx"]), name
        assert same_bits(fj.damping_ratios(lam, Dx, Kx), d["damping_ratios"]), name
        joint_space = fj.joint_damping(J, Dx, c["nullspace_damping_Nms_per_rad"])
        margin = fj.condition18_margin(c["joint_damping_Nms_per_rad"], c["torque_derivative_gain_Nms_per_rad"], joint_space)
        assert same_bits(margin, d["condition18_margin_Nms_per_rad"]), name


def test_joint_stiffness_25_and_the_modal_basis(fj):
    link = np.array([500.0, 800.0, 1200.0])
    joint = np.array([3000.0, 9000.0, 1e4])
    assert same_bits(fj.joint_stiffness_for_link_stiffness(link, joint), 1.0 / (1.0 / link - 1.0 / joint))  # (25) as written
    robot = fj.Robot()
    report = fj.design_report(robot)
    lam, Kx = np.array(report["cartesian_mass_Lambda"]), np.array(report["cartesian_stiffness_Kx"])
    Q, K0 = fj.modal_basis(lam, Kx)
    assert np.allclose(Q @ Q.T, lam, rtol=1e-10, atol=0) and np.allclose(Q @ np.diag(K0) @ Q.T, Kx, rtol=1e-9, atol=1e-6)
    assert np.all(np.diff(K0) >= 0)


def test_a_violated_condition_is_a_design_error(fj):
    with pytest.raises(fj.DesignError, match="K - K_e must be > 0"):
        fj.joint_stiffness_for_link_stiffness([5000.0], [3000.0])
    with pytest.raises(ValueError, match="design 'fast'"):
        fj.damping(np.eye(6), np.eye(6), np.ones(6), design="fast")
