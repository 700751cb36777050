// flexjoint.Robot: a robot file (ROBOT.yaml) and its URDF, checked as every flexctl command checks
// them (robot::load_robot), with the controller it designs.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "flex/robot/board_setup.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/robot/robot.hpp"
#include "handles.hpp"

namespace flex::python {

namespace {

// The node's controller (robot::node_params) as numbers: what the design and the simulator use.
py::dict controller(const robot::Robot& r) {
  const control::ImpedanceParams p = robot::node_params(r);
  const robot::TorqueLoopGains gains = robot::torque_loop_gains(r.config);
  const Eigen::Quaterniond o = p.desired_orientation;
  py::dict d;
  d["cartesian_stiffness"] = model::Matrix6(p.cartesian_stiffness);
  d["damping_ratio"] = model::Vector6(p.damping_ratio);
  d["desired_motor_inertia"] = model::VectorJ(p.desired_motor_inertia);
  d["spring_stiffness_Nm_per_rad"] = model::VectorJ(p.spring_stiffness_Nm_per_rad);
  d["nullspace_stiffness_Nm_per_rad"] = p.nullspace_stiffness_Nm_per_rad;
  d["nullspace_damping_Nms_per_rad"] = p.nullspace_damping_Nms_per_rad;
  d["joint_damping_Nms_per_rad"] = gains.damping_Nms_per_rad;  // the torque loops' D and K_s, for condition (18)
  d["torque_derivative_gain_Nms_per_rad"] = gains.torque_derivative_gain_Nms_per_rad;
  d["desired_position_m"] = Eigen::Vector3d(p.desired_position_m);
  d["desired_orientation_wxyz"] = Eigen::Vector4d(o.w(), o.x(), o.y(), o.z());
  d["torque_limit_Nm"] = model::VectorJ(p.torque_limit_Nm);
  d["torque_rate_limit_Nm_per_s"] = p.torque_rate_limit_Nm_per_s;
  d["period_s"] = p.period_s;
  return d;
}

}  // namespace

void bind_robot(py::module_& m) {
  py::class_<RobotHandle>(m, "Robot", "A robot file (ROBOT.yaml) and its URDF, checked as flexctl checks them")
      .def(py::init([](const std::string& config, const std::vector<std::string>& overrides) {
             return RobotHandle(robot::load_robot(config, overrides));
           }),
           py::arg("config") = "", py::arg("overrides") = std::vector<std::string>{},
           "config: ROBOT.yaml (default: the project's lwr7); overrides: KEY=VALUE as flexctl's --set")
      .def_property_readonly("model", [](RobotHandle& h) -> ModelHandle& { return h.model; }, py::return_value_policy::reference_internal,
                             "its chain (with its own buffers: one thread at a time)")
      .def_property_readonly("name", [](const RobotHandle& h) { return h.robot.config.name; })
      .def_property_readonly("config_path", [](const RobotHandle& h) { return h.robot.config.source; })
      .def_property_readonly("urdf_path", [](const RobotHandle& h) { return h.robot.config.urdf_path; })
      .def_property_readonly("node_rate_hz", [](const RobotHandle& h) { return h.robot.config.node_rate_hz; })
      .def_property_readonly("joint_rate_hz", [](const RobotHandle& h) { return h.robot.config.joint_rate_hz; })
      .def_property_readonly("equilibrium_rad", [](const RobotHandle& h) { return robot::equilibrium(h.robot.config); })
      .def_property_readonly("joint_stiffness_Nm_per_rad", [](const RobotHandle& h) { return robot::stiffness(h.robot.config); },
                             "K, the joints' springs")
      .def("controller", [](const RobotHandle& h) { return controller(h.robot); }, "the node's controller as designed (robot::node_params): K_x, xi, B_theta, K, ...")
      .def("__repr__", [](const RobotHandle& h) { return "<flexjoint.Robot " + h.robot.config.name + " from " + h.robot.config.source + ">"; });
}

}  // namespace flex::python
