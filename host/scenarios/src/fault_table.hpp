// Pieces of the `faults` table shared by its parts (faults.cpp, board_faults.cpp,
// stiffness_online.cpp): an entry (verdict or report), number formatting, the tip's excursion and
// the node's stop over a run, the boards' states and rejections.
#pragma once

#include <string>

#include "common.hpp"

namespace flex::scenarios {

// The node's supervision (flex/node/node_core.hpp): a joint's states missing twice in a row stop
// every joint, in at most 3 node cycles from the joint's failure on, counted as the node counts
// its cycles (the cycle that stops included; joint-silent's detection_cycles).
inline constexpr int kSupervisionCycles = 3;

// A verdict: `passed` says whether the measured `figures` (SI units in their keys) are within the
// bounds the `expected` text states. all_passed is the conjunction of the verdicts.
inline nlohmann::json entry(const std::string& name, const std::string& expected, const std::string& measured, bool passed,
                            nlohmann::json figures = nlohmann::json::object()) {
  return {{"name", name}, {"kind", "verdict"}, {"expected", expected}, {"measured", measured}, {"passed", passed},
          {"figures", std::move(figures)}};
}

// A report: a measurement the design promises nothing about (passed is null, all_passed leaves it
// out).
inline nlohmann::json report(const std::string& name, const std::string& expected, const std::string& measured,
                             nlohmann::json figures) {
  return {{"name", name}, {"kind", "report"}, {"expected", expected}, {"measured", measured}, {"passed", nullptr},
          {"figures", std::move(figures)}};
}

// The largest distance of the link tip from where it started over a run, and when the node
// ordered its stop: the start of the node cycle in which it did (the node decides at its cycle
// start; -1: not yet).
struct Hold {
  Arm& arm;
  closedloop::ClosedLoop& loop;
  Eigen::Vector3d start;
  double max_m = 0.0;
  double node_stop_s = -1.0;
  explicit Hold(Arm& a) : arm(a), loop(a.loop()), start(link_tip(loop).translation()), cycle_start_s_(loop.time_s()) {}
  // Once per node cycle, before it runs (run_for's hook), and after the last.
  void observe(closedloop::ClosedLoop& c, bool track = true) {
    if (track) max_m = std::max(max_m, now_m());
    if (node_stop_s < 0.0 && c.node_stats().stopped) node_stop_s = cycle_start_s_;
    cycle_start_s_ = c.time_s();
  }
  void run(double seconds, Recorder& trace, bool track = true) {
    run_for(arm, seconds, trace, "faults", [&](closedloop::ClosedLoop& c) { observe(c, track); });
    observe(loop, track);
  }
  double now_m() { return (link_tip(loop).translation() - start).norm(); }

 private:
  double cycle_start_s_;
};

inline bool all_in(const closedloop::ClosedLoop& loop, int n, protocol::JointState s) {
  for (int j = 1; j <= n; ++j) {
    if (loop.board(j).state() != s) return false;
  }
  return true;
}

inline std::uint64_t board_rejections(const closedloop::ClosedLoop& loop, int n) {
  std::uint64_t r = 0;
  for (int j = 1; j <= n; ++j) r += loop.board(j).counts().total_rejected();
  return r;
}

// node-silent and joint-silent (bus_faults.cpp): the run, its figures into `summary`.
void node_silent_run(const robot::Robot& robot, Run& run, nlohmann::json& summary);
void joint_silent_run(const robot::Robot& robot, Run& run, nlohmann::json& summary);

// The faults the boards detect themselves, each a table entry (board_faults.cpp).
nlohmann::json torque_sensor_stuck(const robot::Robot& robot, Run& run);
nlohmann::json torque_sensor_saturated(const robot::Robot& robot, Run& run);
nlohmann::json torque_sensor_offset(const robot::Robot& robot, Run& run);
nlohmann::json encoder_jump(const robot::Robot& robot, Run& run);
nlohmann::json bus_off(const robot::Robot& robot, Run& run);
// The stiffness changed online in contact (stiffness_online.cpp).
nlohmann::json stiffness_online(const robot::Robot& robot, Run& run);

}  // namespace flex::scenarios
