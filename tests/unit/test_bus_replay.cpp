// The trace replay's scheduler (trace/bus_replay.hpp) on a fake clock: every frame at its log
// time over the speed on absolute deadlines, the loop's gap, skipped frames, the retry of a
// refused send, late frames counted, a stop honoured between frames.
#include <catch2/catch.hpp>
#include <csignal>

#include "flex/trace/bus_replay.hpp"

using flex::trace::TraceFrame;

namespace {

struct FakeClock {
  double t_s = 100.0;
  double send_cost_s = 0.0;  // each send takes this long (a slow machine)
  double now_s() const { return t_s; }
  void sleep_until(double until_s) { t_s = std::max(t_s, until_s); }
};

TraceFrame frame_at(double t_s, std::uint32_t id) {
  TraceFrame f;
  f.t_ns = static_cast<std::int64_t>(t_s * 1e9);
  f.iface = "can0";
  f.frame.id = id;
  return f;
}

std::vector<TraceFrame> three_frames() { return {frame_at(10.0, 1), frame_at(10.5, 2), frame_at(11.0, 3)}; }

}  // namespace

TEST_CASE("bus replay: every frame at its log time over the speed, from the start plus the lead", "[trace]") {
  FakeClock clock;
  std::vector<std::pair<double, std::uint32_t>> sent;
  flex::trace::BusReplayOptions o;
  o.speed = 2.0;
  const auto s = flex::trace::replay_onto_bus(three_frames(), o, clock, [&](const TraceFrame& f) {
    sent.emplace_back(clock.now_s(), f.frame.id);
    return true;
  });
  REQUIRE(sent.size() == 3);
  CHECK(sent[0].first == Approx(100.01));
  CHECK(sent[1].first == Approx(100.26));
  CHECK(sent[2].first == Approx(100.51));
  CHECK(sent[2].second == 3);
  CHECK(s.sent == 3);
  CHECK(s.loops == 1);
  CHECK(s.late == 0);
  CHECK(s.max_lateness_s == 0.0);
}

TEST_CASE("bus replay: a loop starts one mean frame gap after the last frame, and a stop ends it between frames", "[trace]") {
  FakeClock clock;
  volatile std::sig_atomic_t stop = 0;
  std::vector<double> times;
  flex::trace::BusReplayOptions o;
  o.loop = true;
  o.stop = &stop;
  const auto s = flex::trace::replay_onto_bus(three_frames(), o, clock, [&](const TraceFrame&) {
    times.push_back(clock.now_s());
    if (times.size() == 5) stop = 1;
    return true;
  });
  REQUIRE(times.size() == 5);
  CHECK(times[3] - times[2] == Approx(0.5));  // span 1 s over 2 gaps: the mean gap
  CHECK(times[3] - times[0] == Approx(1.5));
  CHECK(s.sent == 5);
  CHECK(s.loops == 2);
}

TEST_CASE("bus replay: remote, error and extended frames are skipped, and a refused send is retried, then counted failed", "[trace]") {
  FakeClock clock;
  std::vector<TraceFrame> frames = three_frames();
  frames[0].remote = true;
  frames.push_back(frame_at(11.5, 4));
  frames.back().extended = true;
  frames.push_back(frame_at(12.0, 5));
  frames.back().error = true;
  int attempts_2 = 0, attempts_3 = 0;
  const auto s = flex::trace::replay_onto_bus(frames, {}, clock, [&](const TraceFrame& f) {
    if (f.frame.id == 2) return ++attempts_2 >= 3;  // the kernel's queue drains after two refusals
    ++attempts_3;
    return false;  // never: 10 ms of retries, then failed
  });
  CHECK(s.skipped == 3);
  CHECK(attempts_2 == 3);
  CHECK(attempts_3 == 1 + flex::trace::kSendRetries);
  CHECK(s.sent == 1);
  CHECK(s.failed == 1);
  // The retries of frame 3 took 10 ms; it was due at 1 s + lead and is not late (its send was on time).
  CHECK(s.late == 0);
}

TEST_CASE("bus replay: a frame sent more than 1 ms after its time counts as late, with the worst lateness", "[trace]") {
  FakeClock clock;
  flex::trace::BusReplayOptions o;
  o.speed = 100.0;  // 5 ms between frames
  const auto s = flex::trace::replay_onto_bus(three_frames(), o, clock, [&](const TraceFrame&) {
    clock.t_s += 0.008;  // each send takes 8 ms: the second is 3 ms late, the third 6 ms
    return true;
  });
  CHECK(s.sent == 3);
  CHECK(s.late == 2);
  CHECK(s.max_lateness_s == Approx(0.006));
}

TEST_CASE("bus replay: an empty trace sends nothing", "[trace]") {
  FakeClock clock;
  const auto s = flex::trace::replay_onto_bus({}, {}, clock, [](const TraceFrame&) { return true; });
  CHECK(s.sent == 0);
  CHECK(s.loops == 0);
}
