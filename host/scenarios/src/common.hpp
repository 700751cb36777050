// Pieces shared by the scenarios.
#pragma once

#include <cmath>
#include <string>

#include "arm.hpp"
#include "flex/closedloop/closed_loop.hpp"
#include "flex/io/numbers.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/scenarios/scenario.hpp"
#include "flex/sim/contacts.hpp"

namespace flex::scenarios {

// v with `digits` decimals (messages, run names).
inline std::string fixed(double v, int digits) { return io::format_fixed(v, digits); }

// A constant wrench at the tip (the stiffness probe's load).
using sim::ConstantWrench;

// The link-side tip pose (what a tool or a hand at the tip sees).
inline Eigen::Isometry3d link_tip(closedloop::ClosedLoop& loop) { return loop.plant().tip_pose(); }

// [p - p0; rotation vector of R R0^T], base frame.
inline model::Vector6 displacement(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& reference) {
  model::Vector6 d;
  d.head<3>() = pose.translation() - reference.translation();
  const Eigen::AngleAxisd aa(pose.linear() * reference.linear().transpose());
  d.tail<3>() = aa.angle() * aa.axis();
  return d;
}

// Runs `seconds` of node cycles, recording every cycle (energy with V of (15) every cycle).
template <typename PerCycle>
void run_for(Arm& arm, double seconds, Recorder& trace, const std::string& name, PerCycle per_cycle) {
  closedloop::ClosedLoop& loop = arm.loop();
  const double end = loop.time_s() + seconds;
  while (loop.time_s() < end - 1e-9) {
    per_cycle(loop);
    arm.cycle();
    trace.record(loop, loop.energy().total());
    trace.progress(name, loop.time_s(), end);
  }
}

inline nlohmann::json matrix_json(const model::Matrix6& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 6; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < 6; ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

inline nlohmann::json options_json(const closedloop::ClosedLoopOptions& o) {
  return {{"plant_steps_per_tick", o.plant_steps_per_tick}, {"transport_delay_cycles", o.transport_delay_cycles},
          {"sensors", o.ideal_sensors ? "ideal" : "modeled"}, {"velocity_cutoff_hz", o.velocity_cutoff_hz},
          {"seed", o.seed}, {"torque_feedback", o.torque_feedback}, {"motor_friction", o.motor_friction},
          {"transport", o.can_bus ? "can" : "direct"},
          {"bus", {{"format", o.bus.fd ? "fd" : "classic"}, {"nominal_bitrate_bps", o.bus.nominal_bitrate_bps},
                   {"data_bitrate_bps", o.bus.data_bitrate_bps}, {"loss_probability", o.bus.loss_probability},
                   {"corruption_probability", o.bus.corruption_probability}}}};
}

inline model::Matrix6 diagonal6(double x, double y, double z, double r) {
  model::Vector6 d;
  d << x, y, z, r, r, r;
  return d.asDiagonal();
}

}  // namespace flex::scenarios
