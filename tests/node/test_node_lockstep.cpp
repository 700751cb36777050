// The node's protocol side (NodeCore, the code `flexctl node` runs) against the external-node
// closed loop (the code `flexctl virtual-robot` runs), frames passed in process in lockstep: the
// start-up handshake, the pose held, nothing rejected; a silent joint stops every board; the end
// of the session disables them. The same pair runs across a kernel CAN stack in the socketcan tier.
#include <catch2/catch.hpp>
#include <functional>
#include <vector>

#include "flex/common/joint_params_record.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/node/node_core.hpp"
#include "flex/node/node_runner.hpp"
#include "flex/closedloop/virtual_robot.hpp"
#include "flex/robot/controller_setup.hpp"

using namespace flex;

namespace {

const robot::Robot& lwr7() {
  static const auto r = robot::load_robot();
  return r;
}

struct Pair {
  explicit Pair(bool fd, const node::NodeCoreOptions* core_options = nullptr,
                std::function<fw::ParamsStorage*(int, TorqueLoopParams&)> board_storage = {}, closedloop::FaultPlan faults = {})
      : params(robot::impedance_params(lwr7())), controller(lwr7().model),
        core(core_options != nullptr ? *core_options : node::NodeCoreOptions{lwr7().model.n, fd, 2, 100, true}),
        loop(lwr7(), params, options(fd, std::move(board_storage), std::move(faults))), data(lwr7().model) {
    tip0 = model::forward_kinematics(lwr7().model, data, loop.plant().state().q).translation();
  }
  static closedloop::ClosedLoopOptions options(bool fd, std::function<fw::ParamsStorage*(int, TorqueLoopParams&)> board_storage,
                                               closedloop::FaultPlan faults) {
    closedloop::ClosedLoopOptions o;
    o.faults = std::move(faults);
    o.can_bus = true;
    o.external_node = true;
    o.bus.fd = fd;
    o.board_storage = std::move(board_storage);
    return o;
  }
  // One node cycle: the node's frames, then the robot's cycle (the frames reach every board in
  // its first tick); the boards' frames come back for the next node cycle.
  // silent_joint: its states are lost; mute_joint: everything it sends.
  void cycle(int silent_joint = 0, int mute_joint = 0) {
    node::NodeCore::Output out;
    core.cycle(lwr7().model, params, controller, back.data(), static_cast<int>(back.size()), out);
    back.clear();
    protocol::CanFrame tx[64];
    for (int k = 0; k < loop.ticks_per_cycle(); ++k) {
      const int sent = k == 0 ? loop.external_tick(out.frames, out.count, tx, 64) : loop.external_tick(nullptr, 0, tx, 64);
      for (int i = 0; i < sent; ++i) {
        if (silent_joint != 0 && tx[i].id == protocol::frame_id(protocol::kStateLayout, silent_joint)) continue;
        int from = 0;
        if (mute_joint != 0 && protocol::layout_for_id(tx[i].id, from) != nullptr && from == mute_joint) continue;
        back.push_back(tx[i]);
      }
    }
  }
  double tip_error_m() {
    return (model::forward_kinematics(lwr7().model, data, loop.plant().state().q).translation() - tip0).norm();
  }
  control::ImpedanceParams params;
  control::ControllerData controller;
  node::NodeCore core;
  closedloop::ClosedLoop loop;
  model::Data data;
  Eigen::Vector3d tip0;
  std::vector<protocol::CanFrame> back;
};

bool all_boards(const closedloop::ClosedLoop& loop, protocol::JointState s) {
  for (int j = 1; j <= 7; ++j) {
    if (loop.board(j).state() != s) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("node and virtual robot in lockstep: start-up, the pose held, nothing rejected", "[node]") {
  for (const bool fd : {true, false}) {
    INFO((fd ? "CAN FD" : "classic CAN"));
    Pair p(fd);
    CHECK(all_boards(p.loop, protocol::JointState::kBoot));
    p.cycle();  // heartbeat: boot -> ready; the boards report
    CHECK(p.core.phase() == node::NodePhase::kStarting);
    CHECK(all_boards(p.loop, protocol::JointState::kReady));
    p.cycle();  // every joint reported: u = gbar(theta), enable
    CHECK(p.core.phase() == node::NodePhase::kRunning);
    CHECK(all_boards(p.loop, protocol::JointState::kEnabled));
    double max_error = 0.0;
    for (int k = 0; k < 2000; ++k) {
      p.cycle();
      max_error = std::max(max_error, p.tip_error_m());
    }
    CHECK(max_error < 1e-4);  // the arm holds its pose (the issue: within 1 mm)
    CHECK(p.core.stats().states_missing == 0);
    CHECK(p.core.stats().states_received == 7 * 2000);
    CHECK(p.core.counts().total_rejected() == 0);
    for (int j = 1; j <= 7; ++j) CHECK(p.loop.board(j).counts().total_rejected() == 0);
    CHECK_FALSE(p.core.stats().stopped);
    // The session's end: disable (and one last command for a lockstep plant) -> ready, brakes on.
    node::NodeCore::Output out;
    p.core.finish(out);
    protocol::CanFrame tx[64];
    p.loop.external_tick(out.frames, out.count, tx, 64);
    CHECK(all_boards(p.loop, protocol::JointState::kReady));
  }
}

TEST_CASE("node in lockstep: a silent joint stops every board within 3 cycles, a stopped node keeps pacing", "[node]") {
  Pair p(true);
  for (int k = 0; k < 102; ++k) p.cycle();
  REQUIRE(p.core.phase() == node::NodePhase::kRunning);
  const std::uint64_t last_seen = p.core.stats().cycles;
  int cycles = 0;
  while (!p.core.stats().stopped && cycles < 10) {
    p.cycle(4);
    ++cycles;
  }
  CHECK(p.core.stats().stopped_for_joint == 4);
  CHECK(p.core.stats().stop_cycle - last_seen <= 3);
  for (int k = 0; k < 40; ++k) p.cycle(4);  // idle commands pace the plant through the safe reaction
  CHECK(all_boards(p.loop, protocol::JointState::kFault));
  CHECK(p.tip_error_m() < 20e-3);
}

TEST_CASE("node: the state frames of a cycle are counted by identifier, for FD and classic", "[node]") {
  protocol::CanFrame f[3];
  f[0].id = protocol::frame_id(protocol::kStateLayout, 1);
  f[1].id = protocol::frame_id(protocol::kStateLayout, 7);
  f[2].id = protocol::kCommandLayout.base_id;
  CHECK(node::count_state_frames(f, 3, true, 7) == 2);
  f[0].id = protocol::frame_id(protocol::kStateBLayout, 2);
  f[1].id = protocol::frame_id(protocol::kStateALayout, 2);  // the A half does not complete a state
  CHECK(node::count_state_frames(f, 3, false, 7) == 1);
  CHECK(closedloop::completes_command(f[2], true, 7));
  protocol::CanFrame part;
  part.id = protocol::kCommandPartLayout.base_id + 3;
  CHECK(closedloop::completes_command(part, false, 7));
  part.id = protocol::kCommandPartLayout.base_id + 2;
  CHECK_FALSE(closedloop::completes_command(part, false, 7));
}

TEST_CASE("node: more joints than the protocol carries is an error", "[node]") {
  CHECK_THROWS_WITH(node::NodeCore(node::NodeCoreOptions{8, true}), Catch::Contains("1 to 7 joints"));
}

TEST_CASE("pacer and lateness statistics", "[node]") {
  node::LatenessStats s(4);
  for (const double v : {3e-6, 1e-6, 2e-6, 10e-6, 99e-6}) s.add(v);  // the fifth is beyond the capacity
  CHECK(s.count() == 5);
  CHECK(s.max_s() == 99e-6);
  CHECK(s.median_s() == 2e-6);
  CHECK(s.percentile_s(99.0) == 10e-6);
  CHECK_THROWS(node::Pacer(0.0));
}

TEST_CASE("node in lockstep: a board that stops itself stops every joint, restart() brings them back", "[node]") {
  // Joint 5's torque sensor drives its ADC to the rail (once fault_on): the board's own check,
  // then the node's.
  bool fault_on = false;
  closedloop::FaultPlan plan;
  plan.torque = [&fault_on](int j, double, double v) { return j == 5 && fault_on ? 1e4 : v; };
  Pair p(true, nullptr, {}, plan);
  for (int k = 0; k < 102; ++k) p.cycle();
  REQUIRE(p.core.phase() == node::NodePhase::kRunning);
  fault_on = true;
  const std::uint64_t at = p.core.stats().cycles;
  for (int k = 0; k < 5 && !p.core.stats().stopped; ++k) p.cycle();
  CHECK(p.core.stats().stopped);
  CHECK(p.core.stats().stop_reason == node::StopReason::kJointFault);
  CHECK(p.core.stats().stopped_for_joint == 5);
  CHECK(p.core.stats().joint_fault == protocol::FaultCode::kTorqueSensor);
  CHECK(p.core.stats().stop_cycle - at <= 4);
  for (int k = 0; k < 40; ++k) p.cycle();
  CHECK(all_boards(p.loop, protocol::JointState::kFault));
  // Repaired; the operator restarts: reset, every joint ready, enable.
  fault_on = false;
  CHECK(p.core.restart());
  CHECK(p.core.phase() == node::NodePhase::kStarting);
  for (int k = 0; k < 5 && p.core.phase() != node::NodePhase::kRunning; ++k) p.cycle();
  CHECK(p.core.phase() == node::NodePhase::kRunning);
  for (int k = 0; k < 200; ++k) p.cycle();
  CHECK(all_boards(p.loop, protocol::JointState::kEnabled));
  CHECK_FALSE(p.core.stats().stopped);
  CHECK(p.core.stats().restarts == 1);
  CHECK(p.tip_error_m() < 20e-3);
  CHECK_FALSE(p.core.restart());  // only from stopped
}

TEST_CASE("node configures the boards: each runs ROBOT.yaml's set, confirmed by CRC, before the start-up", "[node]") {
  for (const bool fd : {true, false}) {
    INFO((fd ? "CAN FD" : "classic CAN"));
    const node::NodeCoreOptions o = robot::node_core_options(lwr7(), fd, true);
    // Boards that come up with another set (a board that was commissioned elsewhere).
    Pair p(fd, &o, [](int, TorqueLoopParams& params) {
      params.stiffness_Nm_per_rad *= 0.5;
      return nullptr;
    });
    CHECK(p.core.phase() == node::NodePhase::kConfiguring);
    int cycles = 0;
    while (p.core.phase() == node::NodePhase::kConfiguring && cycles < 100) {
      p.cycle();
      ++cycles;
      CHECK(all_boards(p.loop, protocol::JointState::kBoot));  // no heartbeat yet: nothing leaves boot
    }
    REQUIRE(p.core.phase() == node::NodePhase::kStarting);
    CHECK(cycles <= 2 * (kTorqueLoopFieldCount + 3));  // every joint at once, one request each per cycle
    for (int j = 1; j <= 7; ++j) {
      // The torque loop's from ROBOT.yaml and the supervision limits derived from it.
      const TorqueLoopParams robot_set = robot::board_params(lwr7(), j - 1, lwr7().config.controller.torque_rate_limit_Nm_per_s, true);
      const auto& joint = lwr7().config.joints[static_cast<std::size_t>(j - 1)];
      CHECK(p.loop.board(j).config_crc() == params_record_crc(as_binary32(robot_set)));
      CHECK(p.loop.board(j).params().stiffness_Nm_per_rad == static_cast<double>(static_cast<float>(joint.torque_loop.stiffness_Nm_per_rad)));
      CHECK(p.loop.board(j).params().joint_torque_limit_Nm == static_cast<double>(static_cast<float>(joint.joint_torque_limit_Nm)));
      CHECK(p.loop.board(j).params().speed_limit_rad_per_s == static_cast<double>(static_cast<float>(1.5 * joint.speed_limit_rad_per_s)));
    }
    for (int k = 0; k < 10; ++k) p.cycle();
    CHECK(p.core.phase() == node::NodePhase::kRunning);
    CHECK(all_boards(p.loop, protocol::JointState::kEnabled));
    CHECK(p.core.counts().total_rejected() == 0);
  }
}

TEST_CASE("node configures the boards: a refused set names the joint and the rule, and nothing is enabled", "[node]") {
  node::NodeCoreOptions o = robot::node_core_options(lwr7(), true, true);
  o.board_params.params[2].stiffness_Nm_per_rad = -1.0;  // past the host's checks: the board's rules refuse it
  Pair p(true, &o);
  for (int k = 0; k < 100; ++k) p.cycle();
  CHECK(p.core.phase() == node::NodePhase::kStopped);
  const node::NodeStats& s = p.core.stats();
  CHECK(s.stop_reason == node::StopReason::kConfiguration);
  CHECK(s.stopped_for_joint == 3);
  CHECK(s.config.failure == node::ConfigFailure::kRefused);
  CHECK(s.config.status == static_cast<std::uint8_t>(protocol::AckStatus::kInvalidBase) +
                               static_cast<std::uint8_t>(ParamStatus::kStiffnessNotPositive));
  CHECK(all_boards(p.loop, protocol::JointState::kBoot));
  CHECK_FALSE(p.core.restart());  // a reset does not start boards whose configuration failed
}

TEST_CASE("node configures the boards: a board that never answers is named after the retries, nothing is enabled", "[node]") {
  const node::NodeCoreOptions o = robot::node_core_options(lwr7(), true, true);
  Pair p(true, &o);
  const auto limit = (o.board_params.retries + 1) * o.board_params.answer_timeout_cycles + 5;
  for (std::uint32_t k = 0; k < limit; ++k) p.cycle(0, 4);
  CHECK(p.core.phase() == node::NodePhase::kStopped);
  CHECK(p.core.stats().config.failure == node::ConfigFailure::kSilent);
  CHECK(p.core.stats().stopped_for_joint == 4);
  CHECK(all_boards(p.loop, protocol::JointState::kBoot));
}
