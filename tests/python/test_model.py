"""flexjoint.Model against flexctl model --json: the same URDF, the same q, qd, qdd; every
quantity equal bit for bit."""
import numpy as np
import pytest

from conftest import IIWA_URDF, LWR_URDF, flexctl_json, numbers, same_bits

CASES = [(LWR_URDF, "lwr_base", "lwr_tcp"), (IIWA_URDF, "", "")]


@pytest.mark.parametrize("urdf,base,tip", CASES)
def test_every_quantity_equals_the_command_line_bit_for_bit(fj, urdf, base, tip):
    model = fj.load_urdf(str(urdf), base=base, tip=tip)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q, qd, qdd = (rng.uniform(-2.0, 2.0, model.n) for _ in range(3))
        args = ["model", "--urdf", urdf, "--q", numbers(q), "--qd", numbers(qd), "--qdd", numbers(qdd), "--json"]
        if base:
            args += ["--base", base]
        if tip:
            args += ["--tip", tip]
        ref = flexctl_json(*args)
        assert model.n == ref["n"] and model.base_link == ref["base"] and model.tip_link == ref["tip"]
        assert model.joint_names == ref["joints"]
        assert same_bits(model.forward_kinematics(q), ref["pose"])
        assert same_bits(model.jacobian(q), ref["jacobian"])
        assert same_bits(model.mass_matrix(q), ref["mass_matrix"])
        assert same_bits(model.gravity(q), ref["gravity"])
        assert same_bits(model.coriolis(q, qd), ref["coriolis"])
        assert same_bits(model.nonlinear_effects(q, qd), ref["nonlinear_effects"])
        assert same_bits(model.rnea(q, qd, qdd), ref["inverse_dynamics"])
        assert same_bits(model.potential_energy(q), ref["potential_energy"])
        assert same_bits(model.kinetic_energy(q, qd), ref["kinetic_energy"])


def test_a_robots_model_is_its_urdfs_chain(fj):
    robot = fj.Robot()
    q = robot.equilibrium_rad
    alone = fj.load_urdf(robot.urdf_path, base=robot.model.base_link, tip=robot.model.tip_link)
    assert same_bits(robot.model.mass_matrix(q), alone.mass_matrix(q))
    ref = flexctl_json("model", "--q", numbers(q), "--json")
    assert same_bits(robot.model.gravity(q), ref["gravity"])


def test_results_are_the_callers_and_any_array_like_is_taken(fj):
    robot = fj.Robot()
    assert robot.model is robot.model  # the robot's one model, not a copy per access
    model = robot.model
    q = np.zeros(model.n)
    g = model.gravity(q)
    g[:] = 1.0  # the caller's array: the model's buffers are not behind it
    assert not same_bits(model.gravity(q), g)
    strided = np.zeros(2 * model.n)[::2]  # a non-contiguous view is accepted (copied)
    assert same_bits(model.gravity(strided), model.gravity(q))
    assert same_bits(model.gravity(list(q)), model.gravity(q))
