// Pieces of the `faults` table shared by its parts (faults.cpp, board_faults.cpp): an entry,
// number formatting, the tip's excursion over a run, the boards' states and rejections.
#pragma once

#include <sstream>
#include <string>

#include "common.hpp"

namespace flex::scenarios {

inline std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

inline nlohmann::json entry(const std::string& name, const std::string& expected, const std::string& measured, bool passed) {
  return {{"name", name}, {"expected", expected}, {"measured", measured}, {"passed", passed}};
}

// The largest distance of the link tip from where it started, over a run.
struct Hold {
  closedloop::ClosedLoop& loop;
  Eigen::Vector3d start;
  double max_m = 0.0;
  explicit Hold(closedloop::ClosedLoop& l) : loop(l), start(link_tip(l).translation()) {}
  void run(double seconds, Recorder& trace, bool track = true) {
    run_for(loop, seconds, trace, "faults", [&](closedloop::ClosedLoop& c) {
      if (track) max_m = std::max(max_m, (link_tip(c).translation() - start).norm());
    });
  }
  double now_m() { return (link_tip(loop).translation() - start).norm(); }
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

// The faults the boards detect themselves, each a table entry (board_faults.cpp).
nlohmann::json torque_sensor_stuck(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace);
nlohmann::json torque_sensor_saturated(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace);
nlohmann::json torque_sensor_offset(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace);
nlohmann::json encoder_jump(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace);
nlohmann::json bus_off(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace);
// The stiffness changed online in contact (stiffness_online.cpp).
nlohmann::json stiffness_online(const robot::Robot& robot, closedloop::ClosedLoopOptions o, Recorder& trace);

}  // namespace flex::scenarios
