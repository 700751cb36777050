// The cyclic frames' two codecs against each other (fixed_layout.hpp, the layout compiled in,
// against layout.cpp's table path): the same status and values for every frame, and the same
// frame, or the same refusal, for every set of raw values. Called on every fuzzed frame.
#pragma once

#include <cstdint>
#include <climits>
#include <cstdlib>

#include "flex/protocol/fixed_layout.hpp"
#include "flex/protocol/messages.hpp"

namespace fuzz_paths {

inline void require(bool ok) {
  if (!ok) std::abort();
}

inline bool same_frame(const flex::protocol::CanFrame& a, const flex::protocol::CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.fd != b.fd || a.brs != b.brs) return false;
  for (int i = 0; i < flex::protocol::kMaxPayload; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

template <const flex::protocol::Layout& L>
void compare_decode(const flex::protocol::CanFrame& f, int joint) {
  using namespace flex::protocol;
  std::int32_t by_table[kMaxSignals] = {}, fixed[kMaxSignals] = {};
  const DecodeStatus a = decode_raw(L, joint, f, by_table), b = decode_fixed<L>(joint, f, fixed);
  require(a == b);
  for (int i = 0; i < kMaxSignals; ++i) require(by_table[i] == fixed[i]);
}

// One raw value for signal s chosen by selector: its range's ends, just outside them, small, any.
inline std::int32_t pick(const flex::protocol::Signal& s, std::uint8_t selector, std::uint32_t any) {
  const std::int64_t lo = s.min_raw, hi = s.max_raw;
  switch (selector % 6) {
    case 0: return s.min_raw;
    case 1: return s.max_raw;
    case 2: return lo > INT32_MIN ? static_cast<std::int32_t>(lo - 1) : s.min_raw;
    case 3: return hi < INT32_MAX ? static_cast<std::int32_t>(hi + 1) : s.max_raw;
    case 4: return static_cast<std::int32_t>(any & 0x7u);
    default: return static_cast<std::int32_t>(any);
  }
}

template <const flex::protocol::Layout& L>
void compare(const flex::protocol::CanFrame& f, int joint) {
  using namespace flex::protocol;
  compare_decode<L>(f, joint);
  // Raw values from the payload, at and beyond the ranges' ends: the same frame or the same
  // refusal; an encoded frame decodes the same by both, as it is and with one byte changed.
  std::int32_t raw[kMaxSignals];
  for (int i = 0; i < kMaxSignals; ++i) {
    const int k = (4 * i) % kMaxPayload;
    std::uint32_t v = 0;
    for (int byte = 0; byte < 4; ++byte) v |= static_cast<std::uint32_t>(f.data[(k + byte) % kMaxPayload]) << (8 * byte);
    raw[i] = i < L.signal_count ? pick(L.signals[i], f.data[(i + 17) % kMaxPayload], v) : 0;
  }
  CanFrame x, y;
  const bool ok_table = encode_raw(L, joint, raw, x), ok_fixed = encode_fixed<L>(joint, raw, y);
  require(ok_table == ok_fixed);
  if (!ok_table) return;
  require(same_frame(x, y));
  compare_decode<L>(x, joint);
  const int at = f.data[5] % L.length;
  x.data[at] = static_cast<std::uint8_t>(x.data[at] ^ (f.data[6] | 1u));
  compare_decode<L>(x, joint);
}

// Every layout (the codec's encoders and decoders all take the compiled-in path), for every joint
// (and classic command group).
inline void compare_codec_paths(const flex::protocol::CanFrame& f) {
  using namespace flex::protocol;
  compare<kCommandLayout>(f, 0);
  compare<kNodeHeartbeatLayout>(f, 0);
  compare<kControlLayout>(f, 0);
  compare<kBoardQueryLayout>(f, 0);
  compare<kBootDataLayout>(f, 0);
  for (int g = 1; g <= 3; ++g) compare<kCommandPartLayout>(f, g);
  for (int j = 1; j <= kMaxJoints; ++j) {
    compare<kStateLayout>(f, j);
    compare<kStateALayout>(f, j);
    compare<kStateBLayout>(f, j);
    compare<kJointHeartbeatLayout>(f, j);
    compare<kEmergencyLayout>(f, j);
    compare<kParamWriteLayout>(f, j);
    compare<kParamAckLayout>(f, j);
    compare<kScopeRequestLayout>(f, j);
    compare<kScopeStatusLayout>(f, j);
    compare<kScopeDataLayout>(f, j);
    compare<kBoardInfoLayout>(f, j);
    compare<kBootCommandLayout>(f, j);
    compare<kBootStatusLayout>(f, j);
  }
}

}  // namespace fuzz_paths
