// The C++ side of the Python stepping test (test_simulation.py): the simulated robot under the
// Cartesian impedance law, stepped and retuned as the JSON on stdin says, the final state on
// stdout as JSON. flexjoint.Simulation must give the same numbers bit for bit.
//   {"duration_s", "steps": [a, b, c, d], "target": [x, y, z], "orientation_wxyz": [4],
//    "link_stiffness": 6 x 6, "damping_ratio": [6], "wrench": [6]}
// a cycles; the target; b cycles; the stiffness and damping; c cycles; the wrench; d cycles.
#include <iostream>
#include <nlohmann/json.hpp>

#include "flex/api/impedance_laws.hpp"
#include "flex/api/robot_session.hpp"
#include "flex/sim/contacts.hpp"
#include "flex/scenarios/json_matrix.hpp"

int main() {
  using namespace flex;
  const nlohmann::json in = nlohmann::json::parse(std::cin);
  const robot::Robot robot = robot::load_robot();
  auto session = api::RobotSession::simulated(robot);
  api::CartesianImpedance law(session->description(), session->impedance_params());
  api::ControlOptions options;
  options.duration_s = in["duration_s"].get<double>();
  auto control = session->start(law, options);
  const auto steps = in["steps"].get<std::vector<int>>();
  auto run = [&](int cycles) {
    for (int k = 0; k < cycles && control->step(); ++k) {
    }
  };
  run(steps.at(0));
  const auto p = in["target"].get<std::vector<double>>();
  const auto o = in["orientation_wxyz"].get<std::vector<double>>();
  law.set_target(Eigen::Vector3d(p[0], p[1], p[2]), Eigen::Quaterniond(o[0], o[1], o[2], o[3]));
  run(steps.at(1));
  model::Matrix6 K;
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) K(r, c) = in["link_stiffness"][r][c].get<double>();
  }
  model::Vector6 xi, w;
  for (int r = 0; r < 6; ++r) {
    xi[r] = in["damping_ratio"][r].get<double>();
    w[r] = in["wrench"][r].get<double>();
  }
  law.set_link_stiffness(K);
  law.set_damping_ratio(xi);
  run(steps.at(2));
  sim::ConstantWrench wrench;
  wrench.value = w;
  session->simulation().set_tip_force(&wrench);
  run(steps.at(3));
  closedloop::ClosedLoop& loop = session->simulation();
  const sim::PlantState& s = loop.plant().state();
  nlohmann::json out;
  out["t_s"] = loop.time_s();
  out["cycle"] = control->result().cycles;
  out["theta_rad"] = scenarios::json_vector(s.theta);
  out["q_rad"] = scenarios::json_vector(s.q);
  out["tip"] = scenarios::json_rows(Eigen::Matrix4d(loop.plant().tip_pose().matrix()));
  out["tip_wrench"] = scenarios::json_vector(loop.plant().tip_wrench());
  out["u_Nm"] = scenarios::json_vector(loop.command());
  out["tip_error_m"] = law.tip_error_m();
  out["changes_taken"] = law.changes_taken();
  std::cout << out.dump() << "\n";
  session->simulation().set_tip_force(nullptr);
  return 0;
}
