#include "flex/firmware/board_io.hpp"

#include <bit>

namespace flex::fw::board_io {

namespace {

struct Writer {
  std::uint8_t* p;
  void u8(std::uint8_t v) { *p++ = v; }
  void u32(std::uint32_t v) {
    put_i32(static_cast<std::int32_t>(v), p);
    p += 4;
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f64(double v) {
    const auto bits = std::bit_cast<std::uint64_t>(v);
    u32(static_cast<std::uint32_t>(bits & 0xFFFFFFFFu));
    u32(static_cast<std::uint32_t>(bits >> 32));
  }
};

struct Reader {
  const std::uint8_t* p;
  std::uint8_t u8() { return *p++; }
  std::uint32_t u32() {
    const auto v = static_cast<std::uint32_t>(get_i32(p));
    p += 4;
    return v;
  }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64() {
    const std::uint64_t lo = u32();
    const std::uint64_t hi = u32();
    return std::bit_cast<double>(lo | (hi << 32));
  }
};

}  // namespace

int encode_config(const JointAppConfig& c, std::uint8_t* out) {
  Writer w{out};
  for (const std::uint8_t m : kConfigMagic) w.u8(m);
  w.i32(c.joint);
  w.u8(c.classic ? 1 : 0);
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) w.f64(c.params.*f.member);
  const std::uint32_t periods[] = {c.state_period_ticks, c.watchdog_ticks, c.brake_engage_ticks, c.heartbeat_ticks,
                                   c.state_phase_ticks};
  for (const std::uint32_t v : periods) w.u32(v);
  w.i32(c.max_counter_gap);
  w.i32(c.counter_sync_frames);
  return static_cast<int>(w.p - out);
}

bool decode_config(const std::uint8_t* in, JointAppConfig& c) {
  for (int i = 0; i < 4; ++i) {
    if (in[i] != kConfigMagic[i]) return false;
  }
  Reader r{in + 4};
  JointAppConfig d;
  d.joint = r.i32();
  const std::uint8_t classic = r.u8();
  if (classic > 1) return false;
  d.classic = classic == 1;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) d.params.*f.member = r.f64();
  std::uint32_t* const periods[] = {&d.state_period_ticks, &d.watchdog_ticks, &d.brake_engage_ticks, &d.heartbeat_ticks,
                                    &d.state_phase_ticks};
  for (std::uint32_t* v : periods) *v = r.u32();
  d.max_counter_gap = r.i32();
  d.counter_sync_frames = r.i32();
  c = d;
  return true;
}

}  // namespace flex::fw::board_io
