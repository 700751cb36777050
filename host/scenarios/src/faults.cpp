// `faults`: the fault-injection table. Each entry is a short run of the robot holding its pose
// under gravity (over the simulated CAN bus unless it says otherwise), one fault injected, and
// the outcome the design promises, measured (figures in SI units per entry):
//   node-silent, joint-silent   the bus-faults scenarios (bus_faults.cpp), their figures
//   corrupted-burst-1ms         every frame corrupted for 1 node cycle (what the bus transmits
//                               from the burst's start on: the previous cycle's last states still
//                               queued too): every station a corrupted frame is for rejects it by
//                               its CRC (counted against the bus's own record of what it
//                               corrupted); shorter than the boards' watchdog
//                               (3 cycles) and the node's supervision (2 states of a joint in a
//                               row): the robot keeps holding
//   corrupted-burst-5ms         5 cycles: the same count; the node misses 2 states in a row and
//                               stops every joint (the watchdogs expire too): a safe stop
//   loss-1%, loss-10%           i.i.d. frame loss for 2 s, the losses as drawn (4 sigma of the
//                               binomial); two lost states of a joint in a row are a silent joint
//                               to the node, which then stops every joint (the stop checked
//                               against the bus's record of what it lost). At 1 % the node rides
//                               through isolated losses (for at least kMinRide_s, tip within
//                               1 mm); at 10 % it cannot: it stops within kMaxStop_s
//   delay-1 ... delay-5         transport delay of 1 to 5 node cycles (the ideal bus), a release
//                               from 3 cm: stable if the tip returns within 1 mm in 4 s. The
//                               damping design is corrected for 1 cycle: delay-1 is a verdict,
//                               delay-2 ... 5 are reports (the stability boundary)
// summary.json: "scenarios": [{"name", "kind" (verdict or report), "expected", "measured",
// "passed" (null for a report), "figures"}], "all_passed" (over the verdicts) and
// "stable_up_to_delay_cycles".
#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <vector>

#include "fault_table.hpp"
#include "flex/protocol/messages.hpp"

namespace flex::scenarios {


namespace {

using hal::sim::SimBus;

// A joint's two states in a row are lost with probability about n p^2 / (1 + p) per cycle.
// loss-1%: the shortest ride-through that says something (about 16 frames lost, 8 frames a
// cycle); a stop before it has probability 1 - (1 - n p^2 / (1 + p))^200 = 0.13 for a seed:
// the entry then fails, the ride too short to judge. loss-10%: a stop is due after about
// 1 / (n p^2) = 14 cycles; still running after 0.2 s has probability < 1e-5.
constexpr double kMinRide_s = 0.2, kMaxStop_s = 0.2;
// Frame loss is binomial: lost within 4 standard deviations of p x sent (a false alarm 6e-5).
constexpr double kLossSigmas = 4.0;

double cycle_s(const robot::Robot& robot) { return 1.0 / robot.config.node_rate_hz; }

// How many stations decode frame f, so must reject it when it is corrupted (protocol::JointInbox,
// NodeInbox): the node every joint's frame; every board the node's frames for all (command,
// control, heartbeat); one board its own (parameters, scope), a classic command part its group.
int receivers(const protocol::CanFrame& f, int n) {
  int joint = 0;
  const protocol::Layout* l = protocol::layout_for_id(f.id, joint);
  if (l == nullptr) return 0;
  if (l == &protocol::kCommandPartLayout) return std::clamp(n - 3 * (joint - 1), 0, 3);
  if (l->per_joint || l->direction == protocol::Direction::kJointToNode) return joint >= 1 && joint <= n ? 1 : 0;
  return n;
}

// Rejections summed over the boards and the node: by the CRC (the end-to-end check of a payload)
// and for every other reason (the alive counters after a gap).
struct Rejections {
  std::uint64_t crc = 0, other = 0;
};
Rejections rejections(const closedloop::ClosedLoop& loop, int n) {
  Rejections r;
  const auto add = [&](const protocol::FrameCounts& c) {
    const std::uint64_t crc = c.rejected[static_cast<int>(protocol::DecodeStatus::kBadCrc)];
    r.crc += crc;
    r.other += c.total_rejected() - crc;
  };
  for (int j = 1; j <= n; ++j) add(loop.board(j).counts());
  add(loop.node_counts());
  return r;
}

int count_in(const closedloop::ClosedLoop& loop, int n, protocol::JointState s) {
  int k = 0;
  for (int j = 1; j <= n; ++j) k += loop.board(j).state() == s;
  return k;
}

nlohmann::json corrupted_burst(const robot::Robot& robot, Run& run, int cycles) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  o.can_bus = true;
  constexpr double kBurstAt_s = 0.3;  // held from rest until then
  o.faults.bus_bursts.push_back({{kBurstAt_s, kBurstAt_s + cycles * cycle_s(robot)}, 0.0, 1.0});  // every frame corrupted
  Arm arm(robot, robot::impedance_params(robot), o);
  closedloop::ClosedLoop& loop = arm.loop();
  const int n = robot.model.n;
  std::uint64_t must_reject = 0;
  loop.bus().set_fault_monitor([&](const protocol::CanFrame& f, SimBus::Fault fault, double) {
    if (fault == SimBus::Fault::kCorrupted) must_reject += static_cast<std::uint64_t>(receivers(f, n));
  });
  Hold hold(arm);
  hold.run(kBurstAt_s, trace);
  const Rejections before = rejections(loop, n);
  const hal::sim::SimBusStats bus_before = loop.bus().stats();
  const double burst_at_s = loop.time_s();
  const std::uint64_t burst_at_cycle = loop.node_stats().cycles;
  hold.run(cycles * cycle_s(robot), trace);
  hold.run(0.7, trace);
  const Rejections after = rejections(loop, n);
  const std::uint64_t corrupted = loop.bus().stats().corrupted - bus_before.corrupted;
  const std::uint64_t dropped = loop.bus().stats().dropped_rx_full - bus_before.dropped_rx_full;
  const std::uint64_t crc = after.crc - before.crc, other = after.other - before.other;
  const int enabled = count_in(loop, n, protocol::JointState::kEnabled), in_fault = count_in(loop, n, protocol::JointState::kFault);
  const auto& node = loop.node_stats();
  const double stop_after_s = hold.node_stop_s >= 0.0 ? hold.node_stop_s - burst_at_s : -1.0;
  const double stop_after_cycles =
      node.stopped && node.stop_cycle >= burst_at_cycle ? static_cast<double>(node.stop_cycle - burst_at_cycle) : -1.0;
  const nlohmann::json figures = {{"fault_injected_at_s", burst_at_s},
                                  {"frames_corrupted", corrupted},
                                  {"rejections_due", must_reject},
                                  {"rejected_crc", crc},
                                  {"rejected_other", other},
                                  {"frames_dropped_rx_full", dropped},
                                  {"boards_enabled", enabled},
                                  {"boards_in_fault", in_fault},
                                  {"node_stopped", node.stopped},
                                  {"node_stop_after_s", stop_after_s},
                                  {"node_stop_after_cycles", stop_after_cycles},
                                  {"tip_max_m", hold.max_m}};
  const bool all_caught = corrupted > 0 && crc == must_reject;
  const std::string name = "corrupted-burst-" + std::to_string(cycles) + "ms";
  std::string measured = std::to_string(corrupted) + " frames corrupted, " + std::to_string(must_reject) + " receptions of them, " +
                         std::to_string(crc) + " rejected by CRC (" + std::to_string(other) + " other rejections); boards " +
                         std::to_string(enabled) + " enabled, " + std::to_string(in_fault) + " in fault; ";
  measured += node.stopped ? "the node stopped every joint in cycle " + fixed(stop_after_cycles, 0) + " of the burst, " +
                                 fixed(stop_after_s * 1e3, 0) + " ms after it began (" + node::describe(node.stop_reason) + ")"
                           : "the node kept running";
  measured += "; tip moved " + fixed(hold.max_m * 1e3, 3) + " mm";
  if (cycles < 2) {
    return entry(name,
                 "every corrupted frame rejected by CRC at every station it is for (rejections = the corrupted frames' "
                 "receptions, the bus's own record), nothing else rejected; the robot keeps holding: every board enabled, "
                 "the node running, tip within 1 mm",
                 measured, all_caught && other == 0 && enabled == n && !node.stopped && hold.max_m <= 1e-3, figures);
  }
  const bool stop_in_time = node.stopped && node.stop_reason == node::StopReason::kMissingStates && stop_after_cycles >= 1.0 &&
                            stop_after_cycles <= kSupervisionCycles && stop_after_s >= 0.0;
  return entry(name,
               "every corrupted frame rejected by CRC at every station it is for (the same count); the node loses 2 states "
               "in a row and stops every joint within 3 cycles of the burst's start; every board in fault (safe stop), "
               "tip within 20 mm",
               measured, all_caught && stop_in_time && in_fault == n && hold.max_m <= 20e-3, figures);
}
// What the node's stop at cycle `stop` (index of the cycle that starts at stop x cycle_s) is
// explained by, from the cycles in which the bus lost frames: a joint's states missing twice in
// a row (the states of cycles stop - 1 and stop - 2), or a board's watchdog (its commands of 3
// cycles in a row). Returns the losses in a row behind the stop (0: none found).
struct LostFrames {
  std::vector<std::set<long>> state, command;  // per joint (1-based): the cycles that lost its state, its command
  explicit LostFrames(int n) : state(static_cast<std::size_t>(n + 1)), command(static_cast<std::size_t>(n + 1)) {}
  void add(const protocol::CanFrame& f, long cycle, int n) {
    int joint = 0;
    const protocol::Layout* l = protocol::layout_for_id(f.id, joint);
    if (l == &protocol::kStateLayout || l == &protocol::kStateALayout || l == &protocol::kStateBLayout) {
      if (joint >= 1 && joint <= n) state[static_cast<std::size_t>(joint)].insert(cycle);
    } else if (l == &protocol::kCommandLayout || l == &protocol::kCommandPartLayout) {
      for (int j = 1; j <= n; ++j) {
        if (l == &protocol::kCommandLayout || (j - 1) / 3 + 1 == joint) command[static_cast<std::size_t>(j)].insert(cycle);
      }
    }
  }
  // Consecutive cycles in `cycles` ending at `last`.
  static int run_back_from(const std::set<long>& cycles, long last) {
    int k = 0;
    while (cycles.count(last - k) != 0) ++k;
    return k;
  }
  // The longest run of consecutive cycles in `cycles` before `stop`.
  static int longest_before(const std::set<long>& cycles, long stop) {
    int best = 0, run = 0;
    long previous = -2;
    for (const long c : cycles) {
      if (c >= stop) break;
      run = c == previous + 1 ? run + 1 : 1;
      best = std::max(best, run);
      previous = c;
    }
    return best;
  }
};

// What the design promises under i.i.d. loss of p: a ride-through (small p) or a safe stop.
enum class UnderLoss { kRidesThrough, kStops };

nlohmann::json loss(const robot::Robot& robot, Run& run, double p, UnderLoss promise) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  o.can_bus = true;
  o.bus.loss_probability = p;
  Arm arm(robot, robot::impedance_params(robot), o);
  closedloop::ClosedLoop& loop = arm.loop();
  const int n = robot.model.n;
  const double period = cycle_s(robot);
  // A frame belongs to the node cycle its transmission ends in (the node reads at cycle starts).
  LostFrames lost_frames(n);
  std::vector<double> lost_at_s;
  loop.bus().set_fault_monitor([&](const protocol::CanFrame& f, SimBus::Fault fault, double end_s) {
    if (fault != SimBus::Fault::kLost) return;
    lost_frames.add(f, static_cast<long>(std::floor(end_s / period)), n);
    lost_at_s.push_back(end_s);
  });
  constexpr double kRun_s = 2.0;
  const double t0 = loop.time_s();
  Hold hold(arm);
  double running_max_m = 0.0;
  run_for(arm, kRun_s, trace, "faults", [&](closedloop::ClosedLoop& c) {
    hold.observe(c);
    if (hold.node_stop_s < 0.0) running_max_m = std::max(running_max_m, hold.now_m());
  });
  hold.observe(loop);
  const auto& node = loop.node_stats();
  const auto& bus = loop.bus().stats();
  const double sent = static_cast<double>(bus.transmitted), lost = static_cast<double>(bus.lost);
  const double lost_expected = p * sent, sigma = std::sqrt(sent * p * (1.0 - p));
  const bool drawn = bus.lost > 0 && std::abs(lost - lost_expected) <= kLossSigmas * sigma;
  const bool stopped = hold.node_stop_s >= 0.0;
  const double ran_s = stopped ? hold.node_stop_s - t0 : kRun_s;
  std::size_t lost_running = 0;
  for (const double t : lost_at_s) lost_running += !stopped || t < hold.node_stop_s;
  // The stop, explained by the losses behind it.
  int in_a_row = 0;
  bool explained = false;
  if (stopped && node.stopped_for_joint >= 1 && node.stopped_for_joint <= n) {
    const long stop = std::lround(hold.node_stop_s / period);
    const auto j = static_cast<std::size_t>(node.stopped_for_joint);
    if (node.stop_reason == node::StopReason::kMissingStates) {
      in_a_row = LostFrames::run_back_from(lost_frames.state[j], stop - 1);
      explained = in_a_row >= 2;
    } else if (node.stop_reason == node::StopReason::kJointFault && node.joint_fault == protocol::FaultCode::kCommandTimeout) {
      in_a_row = LostFrames::longest_before(lost_frames.command[j], stop);
      explained = in_a_row >= 3;
    }
  }
  // Lossy from the start; the first frame lost is where a replay can first differ.
  const nlohmann::json figures = {{"fault_injected_at_s", lost_at_s.empty() ? t0 : lost_at_s.front()},
                                  {"loss_probability", p},
                                  {"frames_sent", bus.transmitted},
                                  {"frames_lost", bus.lost},
                                  {"frames_lost_expected", lost_expected},
                                  {"frames_lost_sigma", sigma},
                                  {"frames_lost_while_running", lost_running},
                                  {"ran_s", ran_s},
                                  {"node_stopped", stopped},
                                  {"stop_reason", node::describe(node.stop_reason)},
                                  {"stopped_for_joint", node.stopped_for_joint},
                                  {"losses_in_a_row_behind_stop", in_a_row},
                                  {"stop_explained", explained},
                                  {"tip_max_while_running_m", running_max_m},
                                  {"tip_max_m", hold.max_m}};
  const std::string name = "loss-" + fixed(100 * p, 0) + "%";
  std::string measured = "lost " + std::to_string(bus.lost) + " of " + std::to_string(bus.transmitted) + " frames (expected " +
                         fixed(lost_expected, 0) + " +- " + fixed(sigma, 0) + "), " + std::to_string(lost_running) +
                         " of them while the node ran; ran " + fixed(ran_s, 3) + " s, tip within " + fixed(running_max_m * 1e3, 3) +
                         " mm";
  if (stopped) {
    measured += "; then the node stopped every joint: " + std::string(node::describe(node.stop_reason)) + " (joint " +
                std::to_string(node.stopped_for_joint) + ", " + std::to_string(in_a_row) + " of its " +
                (node.stop_reason == node::StopReason::kMissingStates ? "states" : "commands") + " lost in a row" +
                (explained ? "" : ": NOT explained by the losses") + "), tip within " + fixed(hold.max_m * 1e3, 3) + " mm";
  } else {
    measured += "; no stop";
  }
  const bool bounded = running_max_m <= 1e-3 && hold.max_m <= 20e-3 && (!stopped || explained);
  if (promise == UnderLoss::kRidesThrough) {
    return entry(name,
                 "frames lost as drawn (within 4 sigma of p x sent); the node rides through isolated losses for at least 0.2 s "
                 "(frames lost meanwhile) with the tip within 1 mm; a stop (two states of a joint lost in a row, or three "
                 "commands: the bus's record says so) keeps the tip within 20 mm",
                 measured, drawn && ran_s >= kMinRide_s && lost_running > 0 && bounded, figures);
  }
  return entry(name,
               "frames lost as drawn (within 4 sigma of p x sent); no ride-through: two states of a joint lost in a row (on "
               "average after 1 / (n p^2) cycles) or three commands stop every joint, within 0.2 s (the bus's record says "
               "which); the tip within 1 mm until the stop, within 20 mm after",
               measured, drawn && stopped && ran_s <= kMaxStop_s && bounded, figures);
}

nlohmann::json delay(const robot::Robot& robot, Run& run, int cycles) {
  closedloop::ClosedLoopOptions o = run.options;
  Recorder& trace = run.trace;
  o.can_bus = false;
  o.transport_delay_cycles = cycles;
  Arm arm(robot, robot::impedance_params(robot), o);
  closedloop::ClosedLoop& loop = arm.loop();
  // Release from 3 cm: 2 s holding a set point 3 cm off in x, then the set point back at once.
  control::ImpedanceParams& params = loop.params();
  const Eigen::Vector3d target = params.desired_position_m;
  params.desired_position_m = target + Eigen::Vector3d(0.03, 0.0, 0.0);
  run_for(arm, 2.0, trace, "faults", [](closedloop::ClosedLoop&) {});
  params.desired_position_m = target;
  double max_after_m = 0.0;
  bool diverged = false;
  run_for(arm, 4.0, trace, "faults", [&](closedloop::ClosedLoop& c) {
    const double e = c.controller().pose_error.head<3>().norm();
    max_after_m = std::max(max_after_m, e);
    diverged = diverged || !std::isfinite(e) || e > 0.5;
  });
  const double final_m = loop.controller().pose_error.head<3>().norm();
  const bool stable = !diverged && final_m <= 1e-3;
  const std::string name = "delay-" + std::to_string(cycles);
  const std::string measured = std::string(stable ? "stable" : "unstable") + ": final error " + fixed(final_m * 1e3, 3) +
                               " mm, largest " + fixed(max_after_m * 1e3, 1) + " mm";
  const nlohmann::json figures = {
      {"fault_injected_at_s", nullptr}, {"delay_cycles", cycles}, {"stable", stable}, {"final_error_m", final_m}, {"max_error_m", max_after_m}, {"diverged", diverged}};
  const std::string how = "the tip back within 1 mm of the set point 4 s after a 3 cm release, never beyond 0.5 m";
  if (cycles == 1) {
    return entry(name, "stable (the damping design is corrected for 1 cycle of transport delay): " + how, measured, stable, figures);
  }
  return report(name, "report, no verdict (the design assumes 1 cycle): stable or not, " + how, measured, figures);
}

}  // namespace

ScenarioResult faults(const robot::Robot& robot, const closedloop::ClosedLoopOptions& given, const ScenarioContext&) {
  ScenarioResult r(robot);
  nlohmann::json table = nlohmann::json::array();
  // Each entry is a run of its own, runs/NAME (NAME: the entry's name), its figures in the index.
  const auto add = [&](const std::function<nlohmann::json(Run&)>& measure) {
    Run& run = r.start_run("entry-" + std::to_string(table.size() + 1), given);
    nlohmann::json e = measure(run);
    run.name = e["name"].get<std::string>();
    // When the fault came (null: none on the bus, as a transport delay on the ideal bus).
    const nlohmann::json& at = e["figures"]["fault_injected_at_s"];
    if (!run.fault_injected_at_s && at.is_number()) run.fault_injected_at_s = at.get<double>();
    e["figures"]["fault_injected_at_s"] = run.fault_injected_at_s ? nlohmann::json(*run.fault_injected_at_s) : nlohmann::json();
    e["run"] = "runs/" + run.name;
    run.figures = e;
    table.push_back(e);
    return e;
  };
  add([&](Run& run) {
    nlohmann::json s;
    node_silent_run(robot, run, s);
    const double moved = s["max_tip_displacement_m"], rest = s["time_to_rest_s"], after = s["tip_displacement_after_resume_m"];
    return entry("node-silent", "tip moves at most 20 mm and is at rest within 0.5 s; resumed commands move nothing (0.1 mm)",
                 "tip moved " + fixed(moved * 1e3, 3) + " mm, at rest after " + fixed(rest, 3) + " s, " + fixed(after * 1e3, 4) +
                     " mm after the resume",
                 moved <= 20e-3 && rest <= 0.5 && after <= 0.1e-3,
                 {{"tip_max_m", moved}, {"time_to_rest_s", rest}, {"tip_after_resume_m", after}});
  });
  add([&](Run& run) {
    nlohmann::json s;
    joint_silent_run(robot, run, s);
    const bool stopped = s["node_stopped"].get<bool>();
    // null when the node never stopped; negative when it stopped before the joint fell silent.
    const double cycles = stopped ? s["detection_cycles"].get<double>() : -1.0;
    const int joint = s["stopped_for_joint"].get<int>(), silent = s["silent_joint"].get<int>();
    const std::string measured = !stopped     ? std::string("did not stop")
                                 : cycles < 0 ? "stopped " + fixed(-cycles, 0) + " cycles before the joint fell silent"
                                              : "stopped after " + fixed(cycles, 0) + " cycles";
    return entry("joint-silent", "the node stops every joint, for the silent joint, within 3 cycles of the joint's last state",
                 stopped ? measured + ", for joint " + std::to_string(joint) : measured,
                 stopped && joint == silent && cycles >= 0 && cycles <= kSupervisionCycles,
                 {{"node_stopped", stopped},
                  {"silent_joint", silent},
                  {"stopped_for_joint", joint},
                  {"detection_cycles", s["detection_cycles"]},
                  {"detection_s", stopped ? nlohmann::json(cycles * cycle_s(robot)) : nlohmann::json()},
                  {"tip_max_m", s["max_tip_displacement_m"]}});
  });
  add([&](Run& run) { return corrupted_burst(robot, run, 1); });
  add([&](Run& run) { return corrupted_burst(robot, run, 5); });
  add([&](Run& run) { return loss(robot, run, 0.01, UnderLoss::kRidesThrough); });
  add([&](Run& run) { return loss(robot, run, 0.10, UnderLoss::kStops); });
  add([&](Run& run) { return bus_off(robot, run); });
  add([&](Run& run) { return torque_sensor_stuck(robot, run); });
  add([&](Run& run) { return torque_sensor_saturated(robot, run); });
  add([&](Run& run) { return torque_sensor_offset(robot, run); });
  add([&](Run& run) { return encoder_jump(robot, run); });
  add([&](Run& run) { return stiffness_online(robot, run); });
  int stable_up_to = 0;
  for (int d = 1; d <= 5; ++d) {
    const nlohmann::json e = add([&](Run& run) { return delay(robot, run, d); });
    if (e["figures"]["stable"].get<bool>() && stable_up_to == d - 1) stable_up_to = d;
  }
  // Only the verdicts: a report's outcome is information.
  bool all = true;
  for (const auto& e : table) {
    if (e["kind"] == "verdict") all = all && e["passed"].get<bool>();
  }
  r.summary["scenarios"] = table;
  r.summary["all_passed"] = all;
  r.summary["stable_up_to_delay_cycles"] = stable_up_to;
  r.summary["options"] = options_json(given);
  return r;
}

}  // namespace flex::scenarios
