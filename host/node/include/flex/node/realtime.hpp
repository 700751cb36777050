// The real-time side of a cyclic task on Linux: SCHED_FIFO and mlockall when permitted (a notice
// when not), absolute-deadline sleeps on CLOCK_MONOTONIC (clock_nanosleep TIMER_ABSTIME: no drift),
// and the wake-up lateness statistics a real-time loop is judged by.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace flex::node {

struct RealtimeRequest {
  bool sched_fifo = true;
  int priority = 80;  // SCHED_FIFO 1-99; 80: above the kernel's threaded IRQs (50), below watchdogs (99)
  bool lock_memory = true;
};

struct RealtimeResult {
  bool sched_fifo = false;
  bool memory_locked = false;
  std::vector<std::string> notices;  // what could not be done, and why (for the user)
};

// Applies the request to the calling thread / process; never throws for a missing permission.
RealtimeResult enter_realtime(const RealtimeRequest& request);

double monotonic_now_s();
// Sleeps until t_s on CLOCK_MONOTONIC (absolute: no drift over a schedule).
void sleep_until(double t_s);

// Wake-up lateness samples (s), preallocated: add() never allocates; beyond the capacity only
// the count, max and misses go on.
class LatenessStats {
 public:
  explicit LatenessStats(std::size_t capacity);
  void add(double lateness_s);
  std::size_t count() const { return count_; }
  double median_s() const;  // of the stored samples (sorts a copy: call after the loop)
  double percentile_s(double p) const;
  double max_s() const { return max_s_; }

 private:
  std::vector<double> samples_;
  std::size_t count_ = 0;
  double max_s_ = 0.0;
};

// Periodic wake-ups at t0 + k * period. wait() sleeps until the next deadline and returns the
// wake-up lateness. A deadline miss is a cycle whose work ran past the next deadline, or a
// wake-up later than one period; after a miss the schedule skips the periods already gone
// (re-anchored on the same grid) instead of running them back to back.
class Pacer {
 public:
  explicit Pacer(double period_s);
  void start();       // the first deadline is one period from now
  double wait();      // -> lateness of this wake-up (s)
  double deadline_s() const { return next_s_; }  // of the cycle now running
  double period_s() const { return period_s_; }
  std::uint64_t deadline_misses() const { return misses_; }
  std::uint64_t skipped_periods() const { return skipped_; }

 private:
  double period_s_;
  double next_s_ = 0.0;
  bool first_ = true;
  std::uint64_t misses_ = 0, skipped_ = 0;
};

}  // namespace flex::node
