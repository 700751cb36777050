// A CAN frame as bytes in a file or a stream (the board's semihosting CAN port, the bit-exact
// vectors): u16 identifier (little-endian), u8 payload length, u8 flags (bit 0 FD, bit 1 BRS),
// then the payload. Pure functions on byte arrays; decoding validates what it reads.
#pragma once

#include <cstdint>

#include "flex/protocol/can_frame.hpp"

namespace flex::protocol {

inline constexpr int kFrameRecordHeaderBytes = 4;
inline constexpr int kMaxFrameRecordBytes = kFrameRecordHeaderBytes + kMaxPayload;
// A stream of frame groups (one per tick: u8 count, then the records): a group's largest count
// (a board's receive ring holds 8 frames, BoardChannels::kRxFrames).
inline constexpr int kMaxFrameRecordsPerTick = 8;
enum class FrameStreamStatus : std::uint8_t { kOk, kTruncated, kTooManyFrames, kBadFrame, kWriteFailed };

// Writes the record of f to out (kMaxFrameRecordBytes at most); returns its length.
constexpr int encode_frame_record(const CanFrame& f, std::uint8_t* out) {
  out[0] = static_cast<std::uint8_t>(f.id & 0xFFu);
  out[1] = static_cast<std::uint8_t>((f.id >> 8) & 0x07u);
  out[2] = f.len;
  out[3] = static_cast<std::uint8_t>((f.fd ? 1u : 0u) | (f.brs ? 2u : 0u));
  for (int i = 0; i < f.len; ++i) out[kFrameRecordHeaderBytes + i] = f.data[i];
  return kFrameRecordHeaderBytes + f.len;
}

// Reads a record's header into f (payload cleared); false for an identifier beyond 11 bits, a
// length no DLC can express, or unknown flags. The payload (f.len bytes) follows in the stream.
constexpr bool decode_frame_record_header(const std::uint8_t* in, CanFrame& f) {
  const std::uint32_t id = static_cast<std::uint32_t>(in[0]) | (static_cast<std::uint32_t>(in[1]) << 8);
  const bool fd = (in[3] & 1u) != 0;
  if (id > 0x7FFu || (in[3] & ~3u) != 0 || !valid_length(fd, in[2]) || (!fd && (in[3] & 2u) != 0)) return false;
  f = CanFrame{};
  f.id = id;
  f.len = in[2];
  f.fd = fd;
  f.brs = (in[3] & 2u) != 0;
  return true;
}

}  // namespace flex::protocol
