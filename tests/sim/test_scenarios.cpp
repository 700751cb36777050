#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>

#include "flex/io/input_error.hpp"
#include "flex/protocol/messages.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/scenarios/scenario.hpp"

namespace fs = std::filesystem;

namespace {

const flex::robot::Robot& lwr7() {
  static const auto r = flex::robot::load_robot();
  return r;
}

nlohmann::json run(const std::string& name, const flex::robot::Robot& robot = lwr7()) {
  const fs::path dir = fs::temp_directory_path() / ("flex_test_scenario_" + name + "_" + robot.config.name);
  const auto summary = flex::scenarios::run_scenario(name, robot, flex::closedloop::ClosedLoopOptions{}, dir.string());
  // Every scenario writes its trace with the columns and a summary.
  std::ifstream trace(dir / "trace.csv");
  std::string header;
  std::getline(trace, header);
  CHECK(header.rfind("t_s,q_1,", 0) == 0);
  CHECK(header.find(",tau_m_7,x,y,z,qw,qx,qy,qz,fx,fy,fz,energy_J") != std::string::npos);
  CHECK(fs::exists(dir / "summary.json"));
  fs::remove_all(dir);
  return summary;
}

}  // namespace

TEST_CASE("free-motion: V of (15) never rises, the arm returns to the set point", "[scenario]") {
  const auto s = run("free-motion");
  INFO(s.dump());
  CHECK(s["initial_energy_J"].get<double>() > 1.0);
  CHECK(s["max_energy_increase_J"].get<double>() <= 1e-6 * s["initial_energy_J"].get<double>());
  CHECK(s["final_error_m"].get<double>() < 1e-3);
}

TEST_CASE("stiffness-probe: link-side stiffness within 2 % of commanded, uncorrected within 2 % of (26)",
          "[scenario]") {
  const auto s = run("stiffness-probe");
  for (int i = 0; i < 6; ++i) {
    INFO("axis " << i);
    CHECK(s["measured_stiffness"][i][i].get<double>() ==
          Approx(s["commanded_stiffness"][i][i].get<double>()).epsilon(0.02));
    CHECK(s["measured_stiffness_uncorrected"][i][i].get<double>() ==
          Approx(s["predicted_stiffness_uncorrected"][i][i].get<double>()).epsilon(0.02));
  }
  // The correction matters: uncorrected, y is more than 10 % soft.
  CHECK(s["measured_stiffness_uncorrected"][1][1].get<double>() < 0.9 * s["commanded_stiffness"][1][1].get<double>());
}

TEST_CASE("damping-modes: measured xi within 0.1 of 0.7 and of 1.0 on every decoupled direction", "[scenario]") {
  const auto s = run("damping-modes");
  int checked = 0;
  for (const auto& m : s["modes"]) {
    INFO(m.dump());
    CHECK(m["fit_converged"].get<bool>());
    CHECK(std::abs(m["measured_xi"].get<double>() - m["commanded_xi"].get<double>()) <= 0.1);
    ++checked;
  }
  CHECK(checked == 12);
}

TEST_CASE("damping-modes on the iiwa 14's masses: xi within 0.12, the rigid design model's limit", "[scenario]") {
  // A second mass distribution with the same drives. Its fourth mode (55 rad/s) lies close to the
  // big joints' link-on-spring resonance: the links seen through the springs weigh ~23 % more than
  // M + B_theta says (measured frequency 0.90 of the design's), and xi = 1 comes out at 0.90
  // (README "Damping on the real loop"). The bound is that, with a small margin, not the goal.
  static const auto iiwa14 = flex::robot::load_robot(FLEX_TEST_IIWA14_CONFIG);
  const auto s = run("damping-modes", iiwa14);
  int within_goal = 0;
  for (const auto& m : s["modes"]) {
    INFO(m.dump());
    CHECK(m["fit_converged"].get<bool>());
    const double error = std::abs(m["measured_xi"].get<double>() - m["commanded_xi"].get<double>());
    CHECK(error <= 0.12);
    if (error <= 0.1) ++within_goal;
  }
  CHECK(within_goal >= 10);
}

TEST_CASE("human-interaction: force/position slopes within 5 % of the commanded 800 and 5000 N/m", "[scenario]") {
  const auto s = run("human-interaction");
  INFO(s.dump());
  CHECK(s["commanded_x_N_per_m"].get<double>() == 800.0);
  CHECK(s["commanded_y_N_per_m"].get<double>() == 5000.0);
  CHECK(s["slope_x_N_per_m"].get<double>() == Approx(800.0).epsilon(0.05));
  CHECK(s["slope_y_N_per_m"].get<double>() == Approx(5000.0).epsilon(0.05));
}

TEST_CASE("impact: contact kept after the first touch, steady force within 5 % of K_z times the error",
          "[scenario]") {
  const auto s = run("impact");
  INFO(s.dump());
  CHECK(s["touched"].get<bool>());
  CHECK_FALSE(s["contact_lost_after_first_touch"].get<bool>());
  CHECK(s["steady_force_N"].get<double>() == Approx(s["expected_steady_force_N"].get<double>()).epsilon(0.05));
  CHECK(s["peak_force_N"].get<double>() > 2.0 * s["steady_force_N"].get<double>());  // an impact, not a press
  // Torque feedback lowers the Cartesian mass in z (B_theta = B / 2 here).
  CHECK(s["cartesian_mass_z_kg"].get<double>() < 0.95 * s["cartesian_mass_z_without_torque_feedback_kg"].get<double>());
}

TEST_CASE("an unknown scenario is an error that lists the known ones", "[scenario]") {
  CHECK_THROWS_WITH(flex::scenarios::run_scenario("nope", lwr7(), {}, "/tmp/unused"),
                    Catch::Contains("unknown scenario 'nope' (known: stiffness-probe, human-interaction"));
}

TEST_CASE("node-silent over CAN: the boards stop the arm within 20 mm and 0.5 s, resumed commands move nothing",
          "[scenario]") {
  const auto s = run("node-silent");
  INFO(s.dump());
  CHECK(s["max_tip_displacement_m"].get<double>() <= 0.020);
  CHECK(s["time_to_rest_s"].get<double>() <= 0.5);
  CHECK(s["tip_displacement_after_resume_m"].get<double>() < 1e-4);
  for (const auto& b : s["boards_at_end"]) {
    CHECK(b["state"].get<int>() == static_cast<int>(flex::protocol::JointState::kFault));
    CHECK(b["fault"].get<int>() == static_cast<int>(flex::protocol::FaultCode::kCommandTimeout));
    CHECK(b["frames_rejected"].get<int>() == 0);
  }
}

TEST_CASE("joint-silent over CAN: the node notices within 3 cycles and stops every joint", "[scenario]") {
  const auto s = run("joint-silent");
  INFO(s.dump());
  CHECK(s["node_stopped"].get<bool>());
  CHECK(s["stopped_for_joint"].get<int>() == s["silent_joint"].get<int>());
  CHECK(s["detection_cycles"].get<double>() >= 1);
  CHECK(s["detection_cycles"].get<double>() <= 3);
  CHECK(s["max_tip_displacement_m"].get<double>() <= 0.020);
  for (const auto& b : s["boards_at_end"]) {
    CHECK(b["state"].get<int>() == static_cast<int>(flex::protocol::JointState::kFault));
    CHECK(b["fault"].get<int>() == static_cast<int>(flex::protocol::FaultCode::kNodeRequest));
  }
}

TEST_CASE("joint-space impedance (9): (25) realizes the link-side joint stiffness, released, V falls and theta returns",
          "[scenario]") {
  auto robot = lwr7();
  auto& c = robot.config.controller;
  c.mode = "joint";
  c.joint_link_stiffness_Nm_per_rad.assign(robot.config.joints.size(), 500.0);
  c.joint_damping_Nms_per_rad.assign(robot.config.joints.size(), 30.0);
  const auto params = flex::robot::impedance_params(robot);
  REQUIRE(params.mode == flex::control::Mode::kJoint);
  for (int i = 0; i < robot.model.n; ++i) {
    const double k_theta = params.joint_stiffness_Nm_per_rad[i], k_spring = params.spring_stiffness_Nm_per_rad[i];
    CHECK(1.0 / (1.0 / k_theta + 1.0 / k_spring) == Approx(500.0).epsilon(1e-12));  // springs in series: the link sees 500
  }
  flex::closedloop::ClosedLoopOptions options;
  options.ideal_sensors = true;
  flex::closedloop::ClosedLoop loop(robot, params, options);
  flex::model::VectorJ theta = flex::robot::equilibrium(robot.config);
  const flex::model::VectorJ theta0 = theta;
  theta[1] += 0.05;
  theta[3] -= 0.05;
  loop.reset_at_rest(theta);
  double lowest = loop.energy().total(), worst_rise = 0.0;
  for (int k = 0; k < 5000; ++k) {
    loop.cycle();
    const double e = loop.energy().total();
    lowest = std::min(lowest, e);
    worst_rise = std::max(worst_rise, e - lowest);
  }
  CHECK(worst_rise <= 1e-6 * 1.0);
  CHECK((loop.plant().state().theta - theta0).cwiseAbs().maxCoeff() < 1e-3);
}

TEST_CASE("faults: every injected fault ends in its expected outcome, the table has name, expected, measured, passed",
          "[scenario]") {
  const auto s = run("faults");
  INFO(s.dump(1));
  REQUIRE(s["scenarios"].is_array());
  std::set<std::string> names;
  for (const auto& e : s["scenarios"]) names.insert(e["name"].get<std::string>());
  for (const char* expected : {"node-silent", "joint-silent", "corrupted-burst-1ms", "corrupted-burst-5ms", "loss-1%", "loss-10%",
                               "bus-off", "torque-sensor-stuck", "torque-sensor-saturated", "torque-sensor-offset",
                               "encoder-jump", "delay-1", "delay-2", "delay-3", "delay-4", "delay-5"}) {
    INFO("entry " << expected);
    CHECK(names.count(expected) == 1);
  }
  for (const auto& e : s["scenarios"]) {
    CHECK(e.contains("name"));
    CHECK(e.contains("expected"));
    CHECK(e.contains("measured"));
    CHECK(e["passed"].get<bool>());
  }
  CHECK(s["all_passed"].get<bool>());
  CHECK(s["stable_up_to_delay_cycles"].get<int>() >= 1);  // the design's own delay at least
}
