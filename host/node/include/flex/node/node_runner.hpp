// The central node on a real CAN port at its rate: absolute-deadline wake-ups (Pacer), SCHED_FIFO
// and mlockall when permitted, per cycle: read every frame that arrived, wait for missing states
// until the gather deadline, run NodeCore (states, supervision, the law), send. At the end the
// boards are disabled (brakes on) and a summary is returned. The law is any node::ControlLaw
// (api/impedance_laws.hpp: the paper's, retunable while it runs; a user's own). A template over the port
// (hal::CanPort plus wait_readable(timeout_s)): SocketCAN on Linux.
#pragma once

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdint>
#include <string>
#include <vector>

#include "flex/node/node_core.hpp"
#include "flex/node/realtime.hpp"

namespace flex::node {

struct NodeRunOptions {
  double duration_s = 10.0;  // wall time, starting phase included
  std::uint64_t running_cycles = 0;  // also ends the run after this many running cycles (0: no such limit)
  // After a safe stop the node keeps pacing (idle commands: a lockstep robot runs its safe
  // reaction); this many cycles after it, the run ends (0: it runs on to the duration).
  std::uint64_t cycles_after_stop = 0;
  RealtimeRequest realtime{};
  // After its wake-up the node waits at most this fraction of a period for states not yet in
  // (a late joint); then it uses what it has (one missing state is tolerated by NodeCore).
  double gather_fraction = 0.5;
  double start_timeout_s = 5.0;  // no joint state within this: give up (nothing enabled)
  // Lockstep with a virtual robot that advances per command (`flexctl virtual-robot --lockstep`):
  // each cycle waits for every joint's state (up to lockstep_timeout_s of wall time) before it
  // computes, so the loop is deterministic however slow the machine; the rate is at most the
  // configured one (the Pacer still paces), and durations count cycles.
  bool lockstep = false;
  double lockstep_timeout_s = 1.0;
  const volatile std::sig_atomic_t* stop = nullptr;  // set by a signal handler: end early
};

struct NodeRunSummary {
  std::uint64_t cycles = 0, starting_cycles = 0, deadline_misses = 0, skipped_periods = 0;
  std::uint64_t frames_sent = 0, frames_received = 0, frames_rejected = 0, send_failures = 0;
  std::uint64_t states_missing = 0, commands_sent = 0;
  int max_consecutive_missing = 0;
  bool started = false, stopped = false;
  int stopped_for_joint = 0;
  std::uint64_t stop_cycle = 0;  // the running cycle of the safe stop
  StopReason stop_reason = StopReason::kNone;
  ConfigResult config{};  // a failed configuration of the boards (nothing was enabled)
  double lateness_median_s = 0.0, lateness_p99_s = 0.0, lateness_max_s = 0.0;
  RealtimeResult realtime;
};

// How many answers to the node's configuration (board info, parameter acks) a frame set holds.
inline int count_answer_frames(const protocol::CanFrame* rx, int count) {
  int n = 0;
  for (int i = 0; i < count; ++i) {
    const std::uint32_t id = rx[i].id;
    const bool info = id > protocol::kBoardInfoLayout.base_id && id <= protocol::kBoardInfoLayout.base_id + protocol::kMaxJoints;
    const bool ack = id > protocol::kParamAckLayout.base_id && id <= protocol::kParamAckLayout.base_id + protocol::kMaxJoints;
    n += info || ack ? 1 : 0;
  }
  return n;
}

// How many state frames of the joints a frame set holds (by identifier; NodeCore decodes them).
inline int count_state_frames(const protocol::CanFrame* rx, int count, bool fd, int joints) {
  int n = 0;
  for (int i = 0; i < count; ++i) {
    const std::uint32_t id = rx[i].id;
    const std::uint32_t base = fd ? protocol::kStateLayout.base_id : protocol::kStateBLayout.base_id;  // classic: the B half completes
    if (id > base && id <= base + static_cast<std::uint32_t>(joints)) ++n;
  }
  return n;
}

// Waits until frames are readable or the timeout ends. A signal interrupts the wait
// (wait_readable is false): a stop ends it, any other (SIGHUP: a reload) waits on for the rest.
template <typename Port>
bool wait_for_frames(Port& port, double timeout_s, const NodeRunOptions& options) {
  const double until = monotonic_now_s() + timeout_s;
  for (;;) {
    if (port.wait_readable(timeout_s)) return true;
    if (options.stop != nullptr && *options.stop) return false;
    timeout_s = until - monotonic_now_s();
    if (timeout_s <= 0.0) return false;
  }
}

// The law is asked for u every running cycle (and once at the start-up); a law whose finished()
// turns true ends the run after that cycle (the boards disabled as at the end of the duration).
template <typename Port>
NodeRunSummary run_node(ControlLaw& law, double period_s, Port& port, const NodeCoreOptions& core_options,
                        const NodeRunOptions& options) {
  constexpr int kMaxRx = 64;
  NodeRunSummary s;
  NodeCore core(core_options);
  core.set_period(period_s);
  const auto total_cycles = static_cast<std::uint64_t>(std::llround(options.duration_s / period_s));
  LatenessStats lateness(static_cast<std::size_t>(total_cycles) + 16);
  s.realtime = enter_realtime(options.realtime);
  Pacer pacer(period_s);
  protocol::CanFrame rx[kMaxRx];
  NodeCore::Output out;
  const auto send_all = [&] {
    for (int i = 0; i < out.count; ++i) {
      if (!port.send(out.frames[i])) ++s.send_failures;
    }
    out.count = 0;
  };
  pacer.start();
  const double started_at_s = monotonic_now_s();
  for (std::uint64_t k = 0; k < total_cycles; ++k) {
    if (options.stop != nullptr && *options.stop) break;
    lateness.add(pacer.wait());
    int count = port.receive(rx, kMaxRx);
    if (options.lockstep && core.phase() == NodePhase::kConfiguring && k > 0) {
      // The answers to last cycle's requests (a lockstep robot sent them when it took that cycle's command).
      const double until = monotonic_now_s() + options.lockstep_timeout_s;
      while (count < kMaxRx && count_answer_frames(rx, count) < core.configuration_answers_awaited()) {
        const double left = until - monotonic_now_s();
        if (left <= 0.0 || !wait_for_frames(port, left, options)) break;
        count += port.receive(rx + count, kMaxRx - count);
      }
    }
    const bool starting = core.phase() == NodePhase::kStarting;
    if (core.phase() == NodePhase::kRunning || (options.lockstep && starting && k > 0)) {
      const double gather_until = options.lockstep ? monotonic_now_s() + options.lockstep_timeout_s
                                                   : pacer.deadline_s() + options.gather_fraction * period_s;
      while (count < kMaxRx && count_state_frames(rx, count, core_options.fd, core_options.joints) < core_options.joints) {
        const double left = gather_until - monotonic_now_s();
        if (left <= 0.0 || !wait_for_frames(port, left, options)) break;
        count += port.receive(rx + count, kMaxRx - count);
      }
    }
    s.frames_received += static_cast<std::uint64_t>(count);
    core.cycle(law, rx, count, out);
    send_all();
    if (core.phase() == NodePhase::kRunning) s.started = true;
    if (core.phase() == NodePhase::kRunning && (law.finished() || (options.running_cycles > 0 && core.stats().cycles >= options.running_cycles))) break;
    if (core.phase() == NodePhase::kStopped && core.stats().stop_reason == StopReason::kConfiguration) break;  // nothing enabled
    if (core.phase() == NodePhase::kStopped && options.cycles_after_stop > 0 &&
        core.stats().cycles >= core.stats().stop_cycle + options.cycles_after_stop) break;
    const bool before_running = core.phase() == NodePhase::kStarting || core.phase() == NodePhase::kConfiguring;
    if (before_running && monotonic_now_s() - started_at_s > options.start_timeout_s) break;
  }
  const bool never_started = core.phase() == NodePhase::kStarting || core.phase() == NodePhase::kConfiguring ||
                             core.stats().stop_reason == StopReason::kConfiguration;
  if (options.lockstep && !never_started) {
    // The last cycle's states, before the session ends: a lockstep trace then holds every step
    // whole (the states are not used any more).
    int count = port.receive(rx, kMaxRx);
    const double until = monotonic_now_s() + options.lockstep_timeout_s;
    while (count < kMaxRx && count_state_frames(rx, count, core_options.fd, core_options.joints) < core_options.joints) {
      const double left = until - monotonic_now_s();
      if (left <= 0.0 || !wait_for_frames(port, left, options)) break;
      count += port.receive(rx + count, kMaxRx - count);
    }
    s.frames_received += static_cast<std::uint64_t>(count);
  }
  core.finish(out);
  send_all();
  const NodeStats& st = core.stats();
  s.cycles = st.cycles;
  s.starting_cycles = st.starting_cycles;
  s.commands_sent = st.commands_sent;
  s.states_missing = st.states_missing;
  s.max_consecutive_missing = st.max_consecutive_missing;
  s.stopped = st.stopped;
  s.stopped_for_joint = st.stopped_for_joint;
  s.stop_reason = st.stop_reason;
  s.stop_cycle = st.stop_cycle;
  s.config = st.config;
  s.frames_sent = port.status().sent;
  s.frames_rejected = core.counts().total_rejected();
  s.deadline_misses = pacer.deadline_misses();
  s.skipped_periods = pacer.skipped_periods();
  s.lateness_median_s = lateness.median_s();
  s.lateness_p99_s = lateness.percentile_s(99.0);
  s.lateness_max_s = lateness.max_s();
  return s;
}

}  // namespace flex::node
