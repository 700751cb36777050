// The joint board's three contexts on the AN386 (firmware/README.md): the control interrupt from
// CMSDK timer 0 at the tick rate (highest priority), the CAN receive interrupt from timer 1 at the
// times a frame "arrives" (the AN386 has no CAN controller: a mailbox the background fills stands
// in for the controller's receive buffer, and the interrupt copies a frame from it into the
// runtime's receive ring, as a CAN receive interrupt copies from the controller), and the
// background in thread mode, which feeds the CMSDK watchdog only while it runs (a stalled
// background ends in the NMI: fault_record.hpp).
#pragma once

#include <cstdint>

#include "flex/firmware/joint_app.hpp"

namespace flex::hal::mps2 {

struct RuntimeStats {
  std::uint32_t ticks = 0;            // control interrupts run
  std::uint32_t overruns = 0;         // control interrupts that ended after the next tick was due (late ticks)
  std::uint32_t late_frames = 0;      // ticks that began before the background had taken every scheduled frame
  std::uint32_t frames_delivered = 0;
  std::uint32_t frames_never_delivered = 0;  // still in the mailbox when the next schedule came (never silent)
  std::uint32_t frames_filtered = 0;         // not for this board: refused by the acceptance filter
  std::uint32_t control_worst_counts = 0, rx_worst_counts = 0;  // SysTick counts inside each handler
  std::uint32_t command_latency_worst_counts = 0;  // a command frame's arrival to the control tick that took it
};

inline constexpr int kMailboxFrames = 16;

// Starts the control interrupt every reload + 1 timer counts and the watchdog (timeout in timer
// counts, 25 MHz), SysTick free-running for the handlers' timing.
void runtime_start(fw::JointApp& app, std::uint32_t tick_reload, std::uint32_t watchdog_counts);
void runtime_stop();
// The sensor sample the next control interrupt reads (the ADC and encoder registers on a board).
void runtime_set_sensors(const fw::JointInputs& in);
// The controller's acceptance filter: the frames from the node to this joint.
bool runtime_accepts(const protocol::CanFrame& f, int joint);
// Frames to arrive after the given delays (timer counts from now, increasing, each > 0); those the
// acceptance filter refuses (for `joint`) never arrive (counted in frames_filtered).
void runtime_schedule(const protocol::CanFrame* frames, const std::uint32_t* delays, int count, int joint);
bool runtime_all_delivered();
std::uint32_t runtime_ticks();
fw::MotorOutputs runtime_outputs();  // the latest control interrupt's
void runtime_feed_watchdog();       // the background, once per pass
// The background's idle point: every scheduled frame taken from the ring (for late_frames).
void runtime_background_idle();
const RuntimeStats& runtime_stats();

}  // namespace flex::hal::mps2
