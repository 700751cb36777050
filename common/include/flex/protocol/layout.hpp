// Frame layouts as data: every frame of the protocol is a table of signals (Intel byte order, the
// DBC's "@1"), an alive counter among them, and an end-to-end CRC over the frame's data ID and
// every other payload byte. Encoding and decoding are the same generic code for every frame, and
// the DBC file is tested against these tables (tests/unit/test_protocol_dbc.cpp).
#pragma once

#include <cstdint>

#include "flex/protocol/can_frame.hpp"

namespace flex::protocol {

enum class CrcKind : std::uint8_t { kCrc8J1850, kCrc16Ccitt, kCrc32P4 };

constexpr int crc_bytes(CrcKind k) { return k == CrcKind::kCrc8J1850 ? 1 : k == CrcKind::kCrc16Ccitt ? 2 : 4; }

struct Signal {
  const char* name;
  std::uint16_t start_bit;  // bit 0 = least significant bit of byte 0
  std::uint8_t length;      // bits, 1 ... 32
  bool is_signed;
  std::int8_t frac_bits;    // physical value = raw * 2^-frac_bits (the DBC's factor)
  std::int32_t min_raw, max_raw;  // accepted raw range (an enum's values, a format's span)
  const char* unit;
  bool is_float = false;  // IEEE-754 binary32 bits (the DBC's SIG_VALTYPE_ 1), raw range unchecked
};

// The raw span a signal accepts as a number (the DBC's range): an unsigned 32-bit signal takes
// every bit pattern (min_raw and max_raw hold the int32 span its bits are decoded into).
constexpr double span_min_raw(const Signal& s) { return !s.is_signed && s.length == 32 ? 0.0 : s.min_raw; }
constexpr double span_max_raw(const Signal& s) { return !s.is_signed && s.length == 32 ? 4294967295.0 : s.max_raw; }

inline constexpr int kMaxSignals = 17;  // boot_data has 16; one spare (tests/unit/test_e2e.cpp)

enum class Direction : std::uint8_t { kNodeToJoint, kJointToNode };
// Every node cycle; on events; or only while the sending board is not enabled (scope uploads:
// outside the cyclic schedule's worst case).
enum class Timing : std::uint8_t { kCyclic, kSporadic, kOffline };

struct Layout {
  const char* name;
  std::uint16_t base_id;  // CAN identifier; + joint number (1 ...) for per-joint frames
  bool per_joint;
  bool fd;                // an FD-only frame (longer than 8 bytes or an FD variant)
  std::uint8_t length;    // payload bytes on the bus (a valid DLC length)
  Direction direction;
  Timing timing;
  CrcKind crc;
  std::uint8_t crc_byte;  // first byte of the CRC (little-endian)
  std::uint8_t counter;   // index of the alive counter among the signals
  std::uint8_t signal_count;
  Signal signals[kMaxSignals];
};

// The identifier of a layout's frame for joint (1-based; ignored unless per_joint).
constexpr std::uint32_t frame_id(const Layout& l, int joint) {
  return l.per_joint ? static_cast<std::uint32_t>(l.base_id + joint) : l.base_id;
}

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kUnknownId,
  kWrongLength,    // not this frame's length, or FD flag wrong
  kBadCrc,
  kBadPadding,     // bytes outside every signal and the CRC are not zero
  kOutOfRange,     // a signal outside its accepted raw range (unknown enum value, ...)
  kNotFinite,      // a floating-point value that is NaN or infinite
  kCounterRepeated,
  kCounterSkipped,  // more frames missing than the allowed gap (a jump: the stream must resynchronize)
  kCounterStale,    // behind the last accepted counter: delayed, out of order or replayed
  kCounterResync,   // in order after a jump, but not yet the consecutive frames a resynchronization needs
  kCount
};

const char* describe(DecodeStatus s);

// Raw signal values -> frame (payload, zero padding, counter as given, CRC). The values must be
// inside their ranges (encode checks and returns false otherwise, leaving the frame untouched).
bool encode_raw(const Layout& l, int joint, const std::int32_t* raw, CanFrame& out);

// Frame -> raw signal values, sign-extended. Checks length and format, CRC, padding and ranges;
// writes raw only when everything passed (nothing is partly applied).
DecodeStatus decode_raw(const Layout& l, int joint, const CanFrame& in, std::int32_t* raw);

// Bit access on a payload (Intel order), a byte at a time (a signal spans at most 5 bytes).
// Inline: with a layout's constant start and length (fixed_layout.hpp) they fold to a few loads
// and shifts.
constexpr std::uint32_t get_bits(const std::uint8_t* data, int start_bit, int length) {
  const int first = start_bit / 8, shift = start_bit % 8, bytes = (shift + length + 7) / 8;
  std::uint64_t w = 0;
  for (int k = 0; k < bytes; ++k) w |= static_cast<std::uint64_t>(data[first + k]) << (8 * k);
  return static_cast<std::uint32_t>((w >> shift) & ((std::uint64_t{1} << length) - 1u));
}

constexpr void put_bits(std::uint8_t* data, int start_bit, int length, std::uint32_t value) {
  const int first = start_bit / 8, shift = start_bit % 8, bytes = (shift + length + 7) / 8;
  const std::uint64_t mask = ((std::uint64_t{1} << length) - 1u) << shift;
  const std::uint64_t bits = (static_cast<std::uint64_t>(value) << shift) & mask;
  for (int k = 0; k < bytes; ++k) {
    const auto m = static_cast<std::uint8_t>(mask >> (8 * k));
    data[first + k] = static_cast<std::uint8_t>((data[first + k] & ~m) | static_cast<std::uint8_t>(bits >> (8 * k)));
  }
}

constexpr std::int32_t sign_extend(std::uint32_t v, int length) {
  if (length >= 32) return static_cast<std::int32_t>(v);
  const std::uint32_t sign = 1u << (length - 1);
  return static_cast<std::int32_t>(v ^ sign) - static_cast<std::int32_t>(sign);
}

// The bits of a layout's payload that belong to a signal or to the CRC, byte by byte (the rest is
// padding, which must be zero).
struct UsedBits {
  std::uint8_t byte[kMaxPayload];
};
constexpr UsedBits used_bits(const Layout& l) {
  UsedBits u{};
  for (int i = 0; i < l.signal_count; ++i) put_bits(u.byte, l.signals[i].start_bit, l.signals[i].length, 0xFFFFFFFFu);
  for (int k = 0; k < crc_bytes(l.crc); ++k) u.byte[l.crc_byte + k] = 0xFF;
  return u;
}

// The end-to-end CRC of a payload under identifier id (the data ID, little-endian, then every
// byte but the CRC's own).
std::uint32_t frame_crc(const Layout& l, std::uint32_t id, const std::uint8_t* data);

}  // namespace flex::protocol
