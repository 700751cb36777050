// Every frame's codec (codec.cpp): encode_raw and decode_raw for one layout known at compile time.
// The code is generated from the same table (a Layout is a constant expression), so the table
// stays the single source of the frame, the DBC and the generic path: every signal's position,
// width and range, the padding mask and the CRC's kind are constants here, and the loops over
// signals are unrolled. Same checks in the same order as decode_raw, so the same status and
// values for every input (fuzz/fuzz_protocol.cpp compares the two on every frame).
#pragma once

#include <cstdint>
#include <utility>

#include "flex/protocol/crc.hpp"
#include "flex/protocol/layout.hpp"

namespace flex::protocol {

namespace detail {

template <const Layout& L>
inline constexpr UsedBits kUsedBits = used_bits(L);

// A signal's bits at a constant position: the bytes it spans, assembled in a 32-bit word when
// they fit (every signal of the cyclic frames but a misaligned 32-bit one), unrolled.
template <int Start, int Length, std::size_t... K>
constexpr std::uint32_t get_fixed(const std::uint8_t* data, std::index_sequence<K...>) {
  constexpr int first = Start / 8, shift = Start % 8;
  if constexpr (shift + Length <= 32) {
    const std::uint32_t w = ((static_cast<std::uint32_t>(data[first + static_cast<int>(K)]) << (8 * K)) | ...);
    if constexpr (Length == 32) {
      return w;
    } else {
      return (w >> shift) & ((1u << Length) - 1u);
    }
  } else {
    return get_bits(data, Start, Length);
  }
}

template <int Start, int Length, std::size_t... K>
constexpr void put_fixed(std::uint8_t* data, std::uint32_t value, std::index_sequence<K...>) {
  constexpr int first = Start / 8, shift = Start % 8;
  if constexpr (shift + Length <= 32) {
    constexpr std::uint32_t mask = (Length == 32 ? 0xFFFFFFFFu : ((1u << Length) - 1u)) << shift;
    const std::uint32_t bits = (value << shift) & mask;
    ((data[first + static_cast<int>(K)] = static_cast<std::uint8_t>((data[first + static_cast<int>(K)] & ~(mask >> (8 * K))) |
                                                                     (bits >> (8 * K)))),
     ...);
  } else {
    put_bits(data, Start, Length, value);
  }
}

// The bytes a signal spans. On its position and width, not on the Signal: a reference to a
// table's element as a template argument is C++20 that clang 14 (the fuzz build's) does not take.
template <int Start, int Length>
constexpr std::make_index_sequence<static_cast<std::size_t>((Start % 8 + Length + 7) / 8)> kSpan{};

// The payload bytes that hold padding (a bit of no signal and not the CRC), checked to be zero;
// the cyclic frames have none, so nothing is checked for them.
template <const Layout& L, std::size_t... K>
bool padding_zero(const std::uint8_t* data, std::index_sequence<K...>) {
  return (((kUsedBits<L>.byte[K] == 0xFF) || (data[K] & ~kUsedBits<L>.byte[K]) == 0) && ...);
}

template <const Layout& L>
std::uint32_t fixed_crc(std::uint32_t id, const std::uint8_t* data) {
  constexpr int after = L.crc_byte + crc_bytes(L.crc);
  const std::uint8_t data_id[2] = {static_cast<std::uint8_t>(id & 0xFFu), static_cast<std::uint8_t>((id >> 8) & 0xFFu)};
  const auto over = [&](auto crc) {
    crc.add(data_id, 2);
    crc.add(data, L.crc_byte);
    crc.add(data + after, static_cast<std::size_t>(L.length - after));
    return static_cast<std::uint32_t>(crc.value());
  };
  if constexpr (L.crc == CrcKind::kCrc8J1850) {
    return over(Crc8J1850{});
  } else if constexpr (L.crc == CrcKind::kCrc16Ccitt) {
    return over(Crc16Ccitt{});
  } else {
    return over(Crc32P4{});
  }
}

template <const Layout& L, std::size_t... I>
bool decode_signals(const std::uint8_t* data, std::int32_t* values, std::index_sequence<I...>) {
  bool ok = true;
  // In signal order; && stops at the first value out of range (decode_raw does the same).
  ((ok = ok && [&] {
      constexpr const Signal& s = L.signals[I];
      const std::uint32_t bits = get_fixed<s.start_bit, s.length>(data, kSpan<s.start_bit, s.length>);
      values[I] = s.is_signed ? sign_extend(bits, s.length) : static_cast<std::int32_t>(bits);
      return values[I] >= s.min_raw && values[I] <= s.max_raw;
    }()),
   ...);
  return ok;
}

template <const Layout& L, std::size_t... I>
bool signals_in_range(const std::int32_t* raw, std::index_sequence<I...>) {
  return ((raw[I] >= L.signals[I].min_raw && raw[I] <= L.signals[I].max_raw) && ...);
}

template <const Layout& L, std::size_t... I>
void encode_signals(std::uint8_t* data, const std::int32_t* raw, std::index_sequence<I...>) {
  (put_fixed<L.signals[I].start_bit, L.signals[I].length>(data, static_cast<std::uint32_t>(raw[I]),
                                                          kSpan<L.signals[I].start_bit, L.signals[I].length>),
   ...);
}

}  // namespace detail

// decode_raw(L, joint, in, raw), with L's table compiled in.
template <const Layout& L>
DecodeStatus decode_fixed(int joint, const CanFrame& in, std::int32_t* raw) {
  if (in.id != frame_id(L, joint)) return DecodeStatus::kUnknownId;
  if (in.len != L.length || (L.fd && !in.fd)) return DecodeStatus::kWrongLength;
  std::uint32_t crc = 0;
  for (int k = 0; k < crc_bytes(L.crc); ++k) crc |= static_cast<std::uint32_t>(in.data[L.crc_byte + k]) << (8 * k);
  if (crc != detail::fixed_crc<L>(in.id, in.data)) return DecodeStatus::kBadCrc;
  if (!detail::padding_zero<L>(in.data, std::make_index_sequence<L.length>{})) return DecodeStatus::kBadPadding;
  std::int32_t values[kMaxSignals];
  if (!detail::decode_signals<L>(in.data, values, std::make_index_sequence<L.signal_count>{})) return DecodeStatus::kOutOfRange;
  for (int i = 0; i < L.signal_count; ++i) raw[i] = values[i];
  return DecodeStatus::kOk;
}

// Writes L's frame into out in place: the header, the payload's L.length bytes (zeroed first, then
// the signals and the CRC). The bytes past the length are left as they were: no reader looks past
// len (a transmit slot is reused without clearing its 64 bytes).
template <const Layout& L>
void write_fixed(int joint, const std::int32_t* raw, CanFrame& out) {
  out.id = frame_id(L, joint);
  out.len = L.length;
  out.fd = L.fd;
  out.brs = L.fd;
  __builtin_memset(out.data, 0, L.length);  // a constant length: stores inline, no call
  detail::encode_signals<L>(out.data, raw, std::make_index_sequence<L.signal_count>{});
  const std::uint32_t crc = detail::fixed_crc<L>(out.id, out.data);
  for (int k = 0; k < crc_bytes(L.crc); ++k) out.data[L.crc_byte + k] = static_cast<std::uint8_t>((crc >> (8 * k)) & 0xFFu);
}

template <const Layout& L>
bool raw_in_range(const std::int32_t* raw) {
  return detail::signals_in_range<L>(raw, std::make_index_sequence<L.signal_count>{});
}

// encode_raw(L, joint, raw, out), with L's table compiled in: false (out untouched) for a value
// out of range.
template <const Layout& L>
bool encode_fixed(int joint, const std::int32_t* raw, CanFrame& out) {
  if (!raw_in_range<L>(raw)) return false;
  write_fixed<L>(joint, raw, out);
  return true;
}

// A frame of L from raw values that are in range by construction (enums, clamped values): the
// encoders of codec.hpp. Out of range after all, the frame stays empty, as the table path's does.
template <const Layout& L>
CanFrame encode_cyclic(int joint, const std::int32_t* raw) {
  CanFrame f;
  encode_fixed<L>(joint, raw, f);
  return f;
}

// The same into a frame in place (a transmit slot): out of range after all, an empty frame (id
// and length 0), which no one sends.
template <const Layout& L>
void encode_cyclic(int joint, const std::int32_t* raw, CanFrame& out) {
  if (encode_fixed<L>(joint, raw, out)) return;
  out.id = 0;
  out.len = 0;
  out.fd = out.brs = false;
}

}  // namespace flex::protocol
