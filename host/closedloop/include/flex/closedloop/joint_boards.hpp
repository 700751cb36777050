// The robot's joint boards in the simulator: one joint-board application (fw::JointApp, the
// firmware's own source) per joint, powered up with the configuration its flash would hold
// (board_config: the robot's set-up, with the run's storage and identity), ticked together on
// what the plant side reads, their motor torques and brakes driven into it. A board sends nothing
// while it is silent (the fault plan), held (its bootloader has the bus) or bus-off (the fault
// plan's windows, per tick: its CAN controller neither sends nor receives).
#pragma once

#include <functional>
#include <vector>

#include "flex/closedloop/plant_side.hpp"
#include "flex/control/impedance_controller.hpp"
#include "flex/firmware/joint_app.hpp"
#include "flex/robot/robot.hpp"

namespace flex::closedloop {

struct ClosedLoopOptions;

// The joint-board application's configuration of joint index j (0-based) in a loop
// (robot::board_config with the loop's bus format, torque feedback, brake and state phase).
fw::JointAppConfig board_config(const robot::Robot& robot, int j, const control::ImpedanceParams& params,
                                const ClosedLoopOptions& options);

class JointBoards {
 public:
  // Called for every board tick with the board's inputs and the frames it got, before it runs.
  using Tap = std::function<void(int joint, const fw::JointInputs& in, const protocol::CanFrame* frames, int count)>;

  JointBoards(const robot::Robot& robot, const ClosedLoopOptions& options);
  JointBoards(const JointBoards&) = delete;  // refers to its loop's options
  JointBoards& operator=(const JointBoards&) = delete;

  // Every board powered up (boot state, brake on); the loop's parameters give the torque rate limit.
  void power_up_all(const control::ImpedanceParams& params);
  // The board of joint (1-based) powered up again, its configuration, storage and identity asked for anew.
  void power_up(int joint, const control::ImpedanceParams& params);

  // One joint tick at t_s on the clock: board j (0-based) reads plant.inputs(j, t_s), gets the
  // frames source(j, frames) returns (their count), drives its motor torque and brake into the
  // plant, and sends its frames through sink(j, frame) unless it is silent.
  template <typename Source, typename Sink>
  void tick(PlantSide& plant, double t_s, Source&& source, Sink&& sink);
  // One tick outside the clock (the start-up): every board reads the plant at rest and gets the
  // same frames; sink(frame) takes what each sends. The plant is not driven.
  template <typename Sink>
  void tick_at_rest(const PlantSide& plant, const protocol::CanFrame* frames, int count, Sink&& sink);

  // Per node cycle, from the fault plan: the board of joint index j sends nothing (it runs on).
  void set_silent(int j, bool silent) { silent_.at(static_cast<std::size_t>(j)) = silent; }
  void clear_silences() { silent_.assign(silent_.size(), false); }
  void hold_silent(int joint, bool held) { held_.at(static_cast<std::size_t>(joint - 1)) = held; }
  void set_tap(Tap tap) { tap_ = std::move(tap); }

  const fw::JointApp& board(int joint) const { return apps_.at(static_cast<std::size_t>(joint - 1)); }
  bool all_enabled() const;
  // The command each board applies (the u it took from the wire), Nm.
  const model::VectorJ& command() const { return command_; }
  model::VectorJ& command() { return command_; }

 private:
  bool bus_off(int j, double t_s) const;  // the fault plan's bus-off windows
  const robot::Robot& robot_;
  const ClosedLoopOptions& options_;  // the loop's, which owns both
  std::vector<fw::JointApp> apps_;
  std::vector<bool> silent_, held_;
  model::VectorJ command_;
  Tap tap_;
};

template <typename Source, typename Sink>
void JointBoards::tick(PlantSide& plant, double t_s, Source&& source, Sink&& sink) {
  const int n = static_cast<int>(apps_.size());
  plant.begin_tick();
  for (int j = 0; j < n; ++j) {
    const auto js = static_cast<std::size_t>(j);
    fw::JointInputs in = plant.inputs(j, t_s);
    const bool off = bus_off(j, t_s);
    in.bus_off = off;
    const protocol::CanFrame* frames = nullptr;
    int count = source(j, frames);
    if (off) count = 0;  // what arrived is lost to a bus-off controller
    if (tap_) tap_(j + 1, in, frames, count);
    const fw::JointOutputs out = apps_[js].tick(frames, count, in);
    plant.drive(j, out.motor_torque_Nm.to_double(), out.brake, t_s);
    command_[j] = apps_[js].command_Nm().to_double();
    if (silent_[js] || held_[js] || off) continue;
    for (int i = 0; i < out.frame_count; ++i) sink(j, out.frames[i]);
  }
  plant.advance();
}

template <typename Sink>
void JointBoards::tick_at_rest(const PlantSide& plant, const protocol::CanFrame* frames, int count, Sink&& sink) {
  fw::JointOutputs out;
  for (std::size_t j = 0; j < apps_.size(); ++j) {
    const fw::JointInputs in = plant.inputs_at_rest(static_cast<int>(j));
    if (tap_) tap_(static_cast<int>(j) + 1, in, frames, count);
    apps_[j].tick(frames, count, in, out);
    for (int i = 0; i < out.frame_count; ++i) sink(out.frames[i]);
  }
}

}  // namespace flex::closedloop
