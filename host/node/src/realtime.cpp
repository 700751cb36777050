#include "flex/node/realtime.hpp"

#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace flex::node {

RealtimeResult enter_realtime(const RealtimeRequest& request) {
  RealtimeResult r;
  if (request.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      r.notices.push_back(std::string("mlockall failed (") + std::strerror(errno) +
                          "): pages may be swapped or faulted in during a cycle; run as root or raise RLIMIT_MEMLOCK");
    }
  }
  if (request.sched_fifo) {
    sched_param sp{};
    sp.sched_priority = std::clamp(request.priority, sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO));
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      r.sched_fifo = true;
    } else {
      r.notices.push_back(std::string("SCHED_FIFO refused (") + std::strerror(errno) +
                          "): running under the normal scheduler, expect wake-up jitter; run as root or grant CAP_SYS_NICE / rtprio");
    }
  }
  return r;
}

double monotonic_now_s() {
  timespec ts;
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

LatenessStats::LatenessStats(std::size_t capacity) { samples_.reserve(capacity); }

void LatenessStats::add(double lateness_s) {
  ++count_;
  max_s_ = std::max(max_s_, lateness_s);
  if (samples_.size() < samples_.capacity()) samples_.push_back(lateness_s);
}

double LatenessStats::percentile_s(double p) const {
  if (samples_.empty()) return 0.0;
  std::vector<double> sorted = samples_;
  const double rank = std::ceil(p / 100.0 * static_cast<double>(sorted.size())) - 1.0;  // nearest-rank
  const auto k = static_cast<std::size_t>(std::clamp(rank, 0.0, static_cast<double>(sorted.size() - 1)));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  return sorted[k];
}

double LatenessStats::median_s() const { return percentile_s(50.0); }

Pacer::Pacer(double period_s) : period_s_(period_s) {
  if (!(period_s > 0.0)) throw std::invalid_argument("pacer: the period must be > 0");
}

void Pacer::start() {
  next_s_ = monotonic_now_s() + period_s_;
  first_ = true;
}

void sleep_until(double t_s) {
  timespec ts;
  ts.tv_sec = static_cast<time_t>(std::floor(t_s));
  ts.tv_nsec = static_cast<long>((t_s - std::floor(t_s)) * 1e9);
  if (ts.tv_nsec >= 1000000000L) {
    ++ts.tv_sec;
    ts.tv_nsec -= 1000000000L;
  }
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

double Pacer::wait() {
  bool missed = false;
  if (!first_) {
    next_s_ += period_s_;
    const double now = monotonic_now_s();
    if (now > next_s_) {
      missed = true;  // the last cycle's work ran past this deadline
      if (now > next_s_ + period_s_) {
        const double gone = std::floor((now - next_s_) / period_s_);
        skipped_ += static_cast<std::uint64_t>(gone);
        next_s_ += gone * period_s_;
      }
    }
  }
  first_ = false;
  sleep_until(next_s_);
  const double lateness = monotonic_now_s() - next_s_;
  if (missed || lateness > period_s_) ++misses_;  // one per cycle
  return lateness;
}

}  // namespace flex::node
