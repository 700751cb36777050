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
  for (const TickSetting& t : kTickSettings) w.u32(c.*t.member);
  for (const CounterSetting& t : kCounterSettings) w.i32(c.*t.member);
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
  for (const TickSetting& t : kTickSettings) d.*t.member = r.u32();
  for (const CounterSetting& t : kCounterSettings) d.*t.member = r.i32();
  c = d;
  return true;
}

}  // namespace flex::fw::board_io
