// A recorded trace sent onto CAN interfaces at its own timing (flexctl replay --iface): each
// frame at its log time from the first, divided by the speed, on absolute deadlines (no drift);
// looped with one mean frame gap between the end and the next start. Remote, error and extended
// frames are skipped (the protocol's ports send 11-bit data frames only). A send the kernel
// refuses (its queue full) is retried for 10 ms; a frame more than 1 ms behind its time counts
// as late. A template over the clock and the ports, so that a test runs it on a fake clock.
//
//   Clock:  double now_s(); void sleep_until(double t_s);
//   send:   bool send(const TraceFrame& f)     (false: not sent; the port is chosen by f.iface)
#pragma once

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <vector>

#include "flex/trace/candump_log.hpp"

namespace flex::trace {

struct BusReplayOptions {
  double speed = 1.0;   // > 0: 2 sends the trace in half its time
  bool loop = false;    // until stop
  double lead_s = 0.01;  // the first frame this long after the start (the ports are open)
  const volatile std::sig_atomic_t* stop = nullptr;
};

struct BusReplayStats {
  std::uint64_t sent = 0, failed = 0, skipped = 0, late = 0, loops = 0;
  double max_lateness_s = 0.0;
};

inline constexpr double kLateAfter_s = 1e-3;
inline constexpr int kSendRetries = 100;        // x 0.1 ms: a full queue gets 10 ms to drain
inline constexpr double kSendRetryWait_s = 1e-4;

template <typename Clock, typename Send>
BusReplayStats replay_onto_bus(const std::vector<TraceFrame>& frames, const BusReplayOptions& o, Clock& clock, Send&& send) {
  BusReplayStats s;
  if (frames.empty()) return s;
  const auto stopped = [&] { return o.stop != nullptr && *o.stop != 0; };
  const std::int64_t first = frames.front().t_ns;
  const double span_s = 1e-9 * static_cast<double>(frames.back().t_ns - first);
  const double gap_s = frames.size() > 1 ? span_s / static_cast<double>(frames.size() - 1) : 0.0;
  const double start = clock.now_s() + o.lead_s;
  for (double offset = 0.0; !stopped(); offset += (span_s + gap_s) / o.speed) {
    for (const TraceFrame& f : frames) {
      if (stopped()) break;
      if (f.remote || f.error || f.extended) {
        ++s.skipped;
        continue;
      }
      const double due = start + offset + 1e-9 * static_cast<double>(f.t_ns - first) / o.speed;
      clock.sleep_until(due);
      const double lateness = clock.now_s() - due;
      s.max_lateness_s = std::max(s.max_lateness_s, lateness);
      if (lateness > kLateAfter_s) ++s.late;
      bool ok = send(f);
      for (int retry = 0; !ok && retry < kSendRetries; ++retry) {
        clock.sleep_until(clock.now_s() + kSendRetryWait_s);
        ok = send(f);
      }
      ok ? ++s.sent : ++s.failed;
    }
    ++s.loops;
    if (!o.loop) break;
  }
  return s;
}

}  // namespace flex::trace
