// The simulated CAN bus: arbitration by identifier, wire time, delivery, loss and corruption.
#include <algorithm>
#include <catch2/catch.hpp>
#include <vector>

#include "flex/hal/can_port.hpp"
#include "flex/hal/sim/sim_bus.hpp"
#include "flex/protocol/bus_timing.hpp"
#include "flex/protocol/codec.hpp"

using flex::hal::sim::SimBus;
using flex::hal::sim::SimBusConfig;
using flex::protocol::CanFrame;

static_assert(flex::hal::CanPort<flex::hal::sim::SimPort>, "the simulated port meets the HAL contract");

namespace {

CanFrame frame(std::uint32_t id, int len, bool fd = true) {
  CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(len);
  f.fd = fd;
  f.brs = fd;
  for (int i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(i + 1);
  return f;
}

}  // namespace

TEST_CASE("sim bus: the lowest identifier wins, each frame takes its worst-case wire time", "[bus]") {
  SimBus bus(SimBusConfig{}, 3);
  // Three stations queue at the same instant: 0x300, 0x100, 0x200.
  REQUIRE(bus.send(0, frame(0x300, 12), 0.0));
  REQUIRE(bus.send(1, frame(0x100, 12), 0.0));
  REQUIRE(bus.send(2, frame(0x200, 20), 0.0));
  const double t12 = bus.wire_time_s(frame(0x100, 12)), t20 = bus.wire_time_s(frame(0x200, 20));
  const auto bits12 = flex::protocol::worst_case_frame_bits(true, true, 12);
  CHECK(t12 == Approx(bits12.nominal / 1e6 + bits12.data / 5e6));
  bus.run_until(1.0);
  CanFrame got[8];
  // Station 0 sees 0x100 (ends at t12), then 0x200 (ends at t12 + t20).
  CHECK(bus.receive(0, t12 - 1e-9, got, 8) == 0);
  REQUIRE(bus.receive(0, t12 + t20, got, 8) == 2);
  CHECK(got[0].id == 0x100);
  CHECK(got[1].id == 0x200);
  // Station 1 never receives its own frame.
  REQUIRE(bus.receive(1, 1.0, got, 8) == 2);
  CHECK(got[0].id == 0x200);
  CHECK(got[1].id == 0x300);
  CHECK(bus.stats().busy_s == Approx(2 * t12 + t20));
}

TEST_CASE("sim bus: a frame that becomes ready during a transmission waits for the idle bus", "[bus]") {
  SimBus bus(SimBusConfig{}, 2);
  bus.send(0, frame(0x400, 64), 0.0);
  const double t64 = bus.wire_time_s(frame(0x400, 64));
  bus.send(1, frame(0x001, 8), t64 / 2);  // higher priority, but the bus is busy
  bus.run_until(1.0);
  CanFrame got[4];
  REQUIRE(bus.receive(0, 1.0, got, 4) == 1);
  CHECK(got[0].id == 0x001);
  CHECK(bus.receive(0, t64 + bus.wire_time_s(frame(1, 8)) - 1e-9, got, 4) == 0);
}

TEST_CASE("sim bus: classic rates and formats", "[bus]") {
  SimBusConfig classic;
  classic.fd = false;
  SimBus bus(classic, 2);
  CHECK(bus.wire_time_s(frame(0x10, 8, false)) == Approx(135e-6));  // 135 bits at 1 Mbit/s
  CHECK_FALSE(bus.send(0, frame(0x10, 12, true), 0.0));             // FD frame on a classic bus
  CHECK(bus.stats().dropped_tx_full == 1);
}

namespace {

// Station 0 sends joint 1's state once a millisecond (`count` of them); station 1 receives half
// a millisecond later and hands each frame it got to `got`.
template <typename Got>
void send_states(SimBus& bus, int count, Got got) {
  flex::protocol::StateMsg s;
  for (int k = 0; k < count; ++k) {
    s.counter = static_cast<std::uint8_t>(k);
    bus.send(0, flex::protocol::encode_state(s, 1), k * 1e-3);
    bus.run_until(k * 1e-3 + 5e-4);
    CanFrame frames[4];
    const int n = bus.receive(1, k * 1e-3 + 5e-4, frames, 4);
    for (int i = 0; i < n; ++i) got(frames[i]);
  }
}

}  // namespace

TEST_CASE("sim bus: loss and corruption as configured, reproducibly, E2E catches the corruption", "[bus]") {
  SimBusConfig c;
  c.loss_probability = 0.1;
  c.corruption_probability = 0.1;
  c.seed = 7;
  const auto run = [&](SimBusConfig cfg) {
    SimBus bus(cfg, 2);
    int accepted = 0, bad_crc = 0;
    send_states(bus, 2000, [&](const CanFrame& got) {
      flex::protocol::StateMsg m;
      const auto st = flex::protocol::decode_state(got, 1, m);
      accepted += st == flex::protocol::DecodeStatus::kOk;
      bad_crc += st == flex::protocol::DecodeStatus::kBadCrc;
    });
    return std::tuple{bus.stats().lost, bus.stats().corrupted, accepted, bad_crc};
  };
  const auto [lost, corrupted, accepted, bad_crc] = run(c);
  CHECK(lost == Approx(200).margin(50));
  CHECK(corrupted == Approx(180).margin(50));
  CHECK(static_cast<std::uint64_t>(bad_crc) == corrupted);  // every flipped bit is caught
  CHECK(static_cast<std::uint64_t>(accepted) == 2000 - lost - corrupted);
  CHECK(run(c) == run(c));  // same seed, same run
}

TEST_CASE("sim bus: the fault monitor reports every lost and every corrupted frame, as the stations get it", "[bus]") {
  SimBusConfig c;
  c.loss_probability = 0.2;
  c.corruption_probability = 0.2;
  SimBus bus(c, 2);
  std::uint64_t lost = 0, corrupted = 0, corrupted_seen = 0;
  std::vector<CanFrame> corrupted_frames;
  bus.set_fault_monitor([&](const CanFrame& f, SimBus::Fault fault, double end_s) {
    CHECK(end_s > 0.0);
    if (fault == SimBus::Fault::kLost) {
      ++lost;
    } else {
      ++corrupted;
      corrupted_frames.push_back(f);
    }
  });
  send_states(bus, 500, [&](const CanFrame& got) {
    for (const CanFrame& f : corrupted_frames) corrupted_seen += f.len == got.len && std::equal(f.data, f.data + f.len, got.data);
  });
  CHECK(lost == bus.stats().lost);
  CHECK(corrupted == bus.stats().corrupted);
  CHECK(lost > 0);
  CHECK(corrupted > 0);
  CHECK(corrupted_seen == corrupted);  // the monitor has the frame as the receiver got it
}
