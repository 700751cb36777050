#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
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

nlohmann::json run(const std::string& name, const flex::robot::Robot& robot = lwr7(), const flex::scenarios::ScenarioContext& context = {}) {
  // The process id in the name: ctest runs test cases in parallel, and two may run the same scenario.
  const fs::path dir =
      fs::temp_directory_path() / ("flex_test_scenario_" + name + "_" + robot.config.name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto summary = flex::scenarios::run_scenario(name, robot, flex::closedloop::ClosedLoopOptions{}, dir.string(), {}, context);
  // Every run writes its trace with the columns: a scenario of one run into the folder,
  // one of several into runs/NAME/, listed in the summary's index.
  std::vector<fs::path> traces{dir / "trace.csv"};
  if (summary.contains("runs")) {
    CHECK_FALSE(fs::exists(dir / "trace.csv"));
    traces.clear();
    std::set<std::string> names;
    for (const auto& r : summary["runs"]) {
      const std::string run_name = r["name"];
      CHECK(names.insert(run_name).second);
      CHECK(r["folder"] == "runs/" + run_name);
      CHECK(r["trace"] == "runs/" + run_name + "/trace.csv");
      CHECK(r["figures"].is_object());
      CHECK(r["loop"]["cycles"].get<std::size_t>() > 0);
      traces.push_back(dir / r["trace"].get<std::string>());
    }
    CHECK(fs::directory_iterator(dir / "runs") != fs::directory_iterator());
    CHECK(static_cast<std::size_t>(std::distance(fs::directory_iterator(dir / "runs"), fs::directory_iterator())) == names.size());
  }
  for (const auto& path : traces) {
    INFO(path);
    std::ifstream trace(path);
    std::string header;
    std::getline(trace, header);
    CHECK(header.rfind("t_s,q_1,", 0) == 0);
    CHECK(header.find(",tau_m_7,x,y,z,qw,qx,qy,qz,fx,fy,fz,energy_J") != std::string::npos);
  }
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
  // One run per mode and ratio, the modes counted from 1.
  REQUIRE(s["runs"].size() == 12);
  CHECK(s["runs"][0]["name"] == "xi0.7-mode1");
  CHECK(s["runs"][11]["name"] == "xi1.0-mode6");
  CHECK(s["modes"][5]["mode"] == 6);
  CHECK(s["modes"][5]["run"] == "runs/xi0.7-mode6");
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
  CHECK(s["gains"]["source"].get<std::string>().find("Table I") != std::string::npos);
}

TEST_CASE("human-interaction with the user's gains: the config's controller replaces Table I, and the summary says so",
          "[scenario]") {
  auto robot = lwr7();
  robot.config.controller.link_stiffness_N_per_m = {1500.0, 3000.0, 3000.0};
  const auto s = run("human-interaction", robot, {"a test's config"});
  INFO(s.dump());
  CHECK(s["gains"]["source"] == "a test's config");
  CHECK(s["gains"]["link_stiffness_N_per_m"] == nlohmann::json({1500.0, 3000.0, 3000.0}));
  CHECK(s["commanded_x_N_per_m"].get<double>() == 1500.0);
  CHECK(s["commanded_y_N_per_m"].get<double>() == 3000.0);
  CHECK(s["slope_x_N_per_m"].get<double>() == Approx(1500.0).epsilon(0.05));
  CHECK(s["slope_y_N_per_m"].get<double>() == Approx(3000.0).epsilon(0.05));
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
    CHECK(b["state_name"] == "fault");
    CHECK(b["fault"].get<int>() == static_cast<int>(flex::protocol::FaultCode::kCommandTimeout));
    CHECK(b["fault_name"] == "command_timeout");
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
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& e : s["scenarios"]) by_name[e["name"].get<std::string>()] = e;
  for (const char* expected : {"node-silent", "joint-silent", "corrupted-burst-1ms", "corrupted-burst-5ms", "loss-1%", "loss-10%",
                               "bus-off", "torque-sensor-stuck", "torque-sensor-saturated", "torque-sensor-offset",
                               "encoder-jump", "stiffness-online", "delay-1", "delay-2", "delay-3", "delay-4", "delay-5"}) {
    INFO("entry " << expected);
    REQUIRE(by_name.count(expected) == 1);
  }
  // Every entry a verdict that passed, except the delay sweep beyond the design's 1 cycle: reports
  // without a verdict, left out of all_passed.
  const std::set<std::string> reports = {"delay-2", "delay-3", "delay-4", "delay-5"};
  for (const auto& e : s["scenarios"]) {
    const std::string name = e["name"];
    INFO("entry " << name);
    CHECK(e.contains("expected"));
    CHECK(e.contains("measured"));
    REQUIRE(e["figures"].is_object());
    if (reports.count(name) != 0) {
      CHECK(e["kind"] == "report");
      CHECK(e["passed"].is_null());
    } else {
      CHECK(e["kind"] == "verdict");
      CHECK(e["passed"].get<bool>());
    }
  }
  CHECK(s["all_passed"].get<bool>());
  // Each entry is a run of its own, runs/NAME, in the index with the entry as its figures.
  REQUIRE(s["runs"].size() == s["scenarios"].size());
  for (std::size_t k = 0; k < s["runs"].size(); ++k) {
    CHECK(s["runs"][k]["name"] == s["scenarios"][k]["name"]);
    CHECK(s["scenarios"][k]["run"] == s["runs"][k]["folder"]);
    CHECK(s["runs"][k]["figures"]["passed"] == s["scenarios"][k]["passed"]);
  }
  const auto figures = [&](const std::string& name) { return by_name.at(name)["figures"]; };
  const auto num = [](const nlohmann::json& f, const char* key) { return f.at(key).get<double>(); };
  constexpr double kTick_s = 1.0 / 3000.0, kCheck_s = 4 * kTick_s;  // the boards' rate, their check period

  {  // the node and a joint fall silent
    const auto node = figures("node-silent");
    CHECK(num(node, "tip_max_m") <= 0.020);
    CHECK(num(node, "time_to_rest_s") <= 0.5);
    CHECK(num(node, "tip_after_resume_m") <= 0.1e-3);
    const auto joint = figures("joint-silent");
    CHECK(joint["node_stopped"].get<bool>());
    CHECK(joint["stopped_for_joint"] == joint["silent_joint"]);
    CHECK(num(joint, "detection_cycles") >= 0);
    CHECK(num(joint, "detection_cycles") <= 3);
  }
  {  // corrupted bursts: every corrupted frame rejected by every station it is for
    const auto b1 = figures("corrupted-burst-1ms"), b5 = figures("corrupted-burst-5ms");
    // At least a command and the 7 states of a cycle; the command reaches all 7 boards.
    CHECK(num(b1, "frames_corrupted") >= 8);
    CHECK(num(b1, "rejections_due") >= num(b1, "frames_corrupted") + 6);
    CHECK(b1["rejected_crc"] == b1["rejections_due"]);
    CHECK(num(b1, "rejected_other") == 0);
    CHECK(num(b1, "boards_enabled") == 7);
    CHECK_FALSE(b1["node_stopped"].get<bool>());
    CHECK(num(b1, "tip_max_m") <= 1e-3);
    CHECK(num(b5, "frames_corrupted") >= 5 * 8);
    CHECK(b5["rejected_crc"] == b5["rejections_due"]);
    CHECK(num(b5, "boards_in_fault") == 7);
    CHECK(num(b5, "node_stop_after_cycles") >= 1);
    CHECK(num(b5, "node_stop_after_cycles") <= 3);
    CHECK(num(b5, "node_stop_after_s") >= 0.0);
    CHECK(num(b5, "node_stop_after_s") <= 3e-3 + 1e-9);
    CHECK(num(b5, "tip_max_m") <= 0.020);
  }
  {  // frame loss: lost as drawn; 1 % ridden through for 0.2 s, 10 % a safe stop within 0.2 s
    for (const char* name : {"loss-1%", "loss-10%"}) {
      INFO(name);
      const auto f = figures(name);
      const double p = num(f, "loss_probability"), sent = num(f, "frames_sent");
      CHECK(num(f, "frames_lost") > 0);
      CHECK(std::abs(num(f, "frames_lost") - p * sent) <= 4.0 * std::sqrt(sent * p * (1.0 - p)));
      CHECK(num(f, "tip_max_while_running_m") <= 1e-3);
      CHECK(num(f, "tip_max_m") <= 0.020);
      if (f["node_stopped"].get<bool>()) {
        CHECK(f["stop_explained"].get<bool>());
        CHECK(num(f, "losses_in_a_row_behind_stop") >= 2);
      }
    }
    const auto low = figures("loss-1%"), high = figures("loss-10%");
    CHECK(num(low, "ran_s") >= 0.2);
    CHECK(num(low, "frames_lost_while_running") > 0);
    CHECK(high["node_stopped"].get<bool>());
    CHECK(num(high, "ran_s") <= 0.2);
  }
  {  // bus-off: the board within a check period, the node within 3 cycles, a restart holds
    const auto f = figures("bus-off");
    CHECK(f["fault"] == "bus_off");
    CHECK(num(f, "board_detected_after_s") >= 0.0);
    CHECK(num(f, "board_detected_after_s") <= kCheck_s + 0.5 * kTick_s);
    CHECK(num(f, "node_stop_after_cycles") >= 1);
    CHECK(num(f, "node_stop_after_cycles") <= 3);
    CHECK(num(f, "node_stop_after_s") >= 0.0);
    CHECK(num(f, "node_stop_after_s") <= 3e-3 + 1e-9);
    CHECK(num(f, "bus_off_count") == 1);
    CHECK(num(f, "tip_max_m") <= 0.020);
    CHECK(f["running_after_restart"].get<bool>());
    CHECK(num(f, "tip_max_after_restart_m") <= 0.020);
  }
  {  // the boards' own checks: latency from the fault's size, the node within 2 cycles
    for (const char* name : {"torque-sensor-stuck", "torque-sensor-saturated", "torque-sensor-offset", "encoder-jump"}) {
      INFO(name);
      const auto f = figures(name);
      CHECK(num(f, "detected_after_s") >= num(f, "expected_earliest_s") - 0.5 * kTick_s);
      CHECK(num(f, "detected_after_s") <= num(f, "expected_latest_s") + 0.5 * kTick_s);
      CHECK(num(f, "node_reaction_s") > 0.0);
      CHECK(num(f, "node_reaction_s") <= 2e-3 + 0.5 * kTick_s);
      CHECK(f["all_stopped"].get<bool>());
      CHECK(num(f, "tip_max_m") <= 0.020);
    }
    CHECK(figures("torque-sensor-saturated")["fault"] == "torque_sensor");
    CHECK(figures("encoder-jump")["fault"] == "encoder");
    for (const char* name : {"torque-sensor-saturated", "encoder-jump"}) {
      INFO(name);
      CHECK(num(figures(name), "detected_after_s") <= kCheck_s + 0.5 * kTick_s);
    }
    // An offset of 40 % of rating: the residual (K_O = 50 1/s) passes 10 % after -ln(1 - 0.1 / 0.4) / 50
    // = 5.75 ms; 10 % -+ 3.6 % (what its model leaves out) bound it, plus a check period.
    const auto offset = figures("torque-sensor-offset");
    const auto crossing = [](double limit) { return -std::log(1.0 - limit / 0.4) / 50.0; };
    CHECK(offset["fault"] == "torque_sensor");
    const double rating_Nm = lwr7().config.joints[1].joint_torque_limit_Nm;  // joint 2
    CHECK(num(offset, "sensor_error_max_Nm") == Approx(0.4 * rating_Nm).margin(0.01 * rating_Nm));
    CHECK(num(offset, "expected_nominal_s") == Approx(crossing(0.1)).margin(kTick_s));
    CHECK(num(offset, "detected_after_s") >= crossing(0.1 - 0.036) - kTick_s);
    CHECK(num(offset, "detected_after_s") <= crossing(0.1 + 0.036) + kCheck_s + kTick_s);
    // A stuck sensor shows nothing until the load moves (the push 10 ms after the freeze).
    const auto stuck = figures("torque-sensor-stuck");
    CHECK(stuck["fault"] == "torque_sensor");
    CHECK(num(stuck, "expected_earliest_s") > 0.010);
    CHECK(num(stuck, "expected_latest_s") < 0.100);
  }
  {  // stiffness online: V's growth against the measured work and injection, the rate limit
    const auto f = figures("stiffness-online");
    CHECK(num(f, "stiffening_injected_J") > 0.0);
    CHECK(num(f, "max_excess_J") <= num(f, "stiffening_injected_J") + 1e-3);
    CHECK(num(f, "max_balance_J") <= 1e-3);
    // The transition's own account of what it paid out agrees with the measured injection.
    CHECK(num(f, "tank_paid_out_J") == Approx(num(f, "stiffening_injected_J")).margin(1e-3));
    CHECK(num(f, "max_step_per_cycle") <= 1e-3 * (1.0 + 1e-9));
    CHECK(num(f, "softening_took_s") >= 0.998);
    CHECK(num(f, "stiffening_reached") > 0.0);
    CHECK(num(f, "stiffening_reached") < 1.0);  // the tank holds what the approach dissipated
    CHECK(f["in_contact"].get<bool>());
  }
  {  // transport delay: 1 cycle (the design's) stable, the boundary reported
    const auto d1 = figures("delay-1");
    CHECK(d1["stable"].get<bool>());
    CHECK(num(d1, "final_error_m") <= 1e-3);
    int stable_up_to = 0;
    for (int d = 1; d <= 5; ++d) {
      if (figures("delay-" + std::to_string(d))["stable"].get<bool>() && stable_up_to == d - 1) stable_up_to = d;
    }
    CHECK(s["stable_up_to_delay_cycles"].get<int>() == stable_up_to);
    CHECK(stable_up_to >= 1);
  }
}
