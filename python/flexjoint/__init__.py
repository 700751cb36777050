"""flexjoint: Cartesian impedance control of flexible-joint arms, from Python.

The C++ library under numpy arrays (the same code as flexctl, the same numbers bit for bit):

    import flexjoint as fj
    robot = fj.Robot()                      # the project's lwr7; fj.Robot("my/robot.yaml", ["robot.node_rate_hz=500"])
    model = robot.model                     # or fj.load_urdf("arm.urdf", base="base", tip="tcp")
    M = model.mass_matrix(robot.equilibrium_rad)
    report = fj.design_report(robot)        # flexctl design --json as a dict
    run = fj.run_scenario("human-interaction")   # run["trace"]["t_s"], run["summary"]
    log = fj.decode_candump("can.log")      # log["signals"]["state_3.theta"]["value"]

Errors are exceptions with flexctl's messages: InputError and DesignError (both ValueError).
"""
import os as _os

from ._flexjoint import *  # noqa: F401,F403
from ._flexjoint import InputError, DesignError, _set_package_data_dir

__version__ = "@PROJECT_VERSION@"

# Installed as PREFIX/lib/python3/dist-packages/flexjoint: the robots and scenarios are in
# PREFIX/share/flexjoint.
_share = _os.path.normpath(_os.path.join(_os.path.dirname(__file__), "..", "..", "..", "..", "share", "flexjoint"))
if _os.path.isdir(_share):
    _set_package_data_dir(_share)
