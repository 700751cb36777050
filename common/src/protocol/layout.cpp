#include "flex/protocol/layout.hpp"

#include "flex/protocol/crc.hpp"

namespace flex::protocol {

namespace {

// The data ID (the frame's identifier, little-endian) first, then every byte but the CRC's: a
// frame that arrives under another identifier fails the check.
template <typename Crc>
std::uint32_t crc_over(const Layout& l, std::uint32_t id, const std::uint8_t* data) {
  const std::uint8_t data_id[2] = {static_cast<std::uint8_t>(id & 0xFFu), static_cast<std::uint8_t>((id >> 8) & 0xFFu)};
  const int after = l.crc_byte + crc_bytes(l.crc);
  Crc c;
  c.add(data_id, 2);
  c.add(data, l.crc_byte);
  c.add(data + after, static_cast<std::size_t>(l.length - after));
  return c.value();
}

std::uint32_t compute_crc(const Layout& l, std::uint32_t id, const std::uint8_t* data) {
  switch (l.crc) {
    case CrcKind::kCrc8J1850: return crc_over<Crc8J1850>(l, id, data);
    case CrcKind::kCrc16Ccitt: return crc_over<Crc16Ccitt>(l, id, data);
    case CrcKind::kCrc32P4:
    default: return crc_over<Crc32P4>(l, id, data);
  }
}

bool in_range(const Signal& s, std::int32_t raw) { return raw >= s.min_raw && raw <= s.max_raw; }

}  // namespace

const char* describe(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return "ok";
    case DecodeStatus::kUnknownId: return "unknown identifier";
    case DecodeStatus::kWrongLength: return "wrong length or format";
    case DecodeStatus::kBadCrc: return "bad end-to-end CRC";
    case DecodeStatus::kBadPadding: return "non-zero padding";
    case DecodeStatus::kOutOfRange: return "value out of range";
    case DecodeStatus::kNotFinite: return "value not finite";
    case DecodeStatus::kCounterRepeated: return "alive counter repeated";
    case DecodeStatus::kCounterSkipped: return "alive counter skipped beyond the allowed gap";
    case DecodeStatus::kCounterStale: return "alive counter behind the last accepted (delayed, out of order or replayed)";
    case DecodeStatus::kCounterResync: return "alive counter resynchronizing after a jump";
    case DecodeStatus::kCount: break;
  }
  return "unknown status";
}

std::uint32_t frame_crc(const Layout& l, std::uint32_t id, const std::uint8_t* data) { return compute_crc(l, id, data); }

bool encode_raw(const Layout& l, int joint, const std::int32_t* raw, CanFrame& out) {
  for (int i = 0; i < l.signal_count; ++i) {
    if (!in_range(l.signals[i], raw[i])) return false;
  }
  CanFrame f;
  f.id = frame_id(l, joint);
  f.len = l.length;
  f.fd = l.fd;
  f.brs = l.fd;
  for (int i = 0; i < l.signal_count; ++i) {
    const Signal& s = l.signals[i];
    put_bits(f.data, s.start_bit, s.length, static_cast<std::uint32_t>(raw[i]));
  }
  const std::uint32_t crc = compute_crc(l, f.id, f.data);
  for (int k = 0; k < crc_bytes(l.crc); ++k) f.data[l.crc_byte + k] = static_cast<std::uint8_t>((crc >> (8 * k)) & 0xFFu);
  out = f;
  return true;
}

DecodeStatus decode_raw(const Layout& l, int joint, const CanFrame& in, std::int32_t* raw) {
  if (in.id != frame_id(l, joint)) return DecodeStatus::kUnknownId;
  if (in.len != l.length || (l.fd && !in.fd)) return DecodeStatus::kWrongLength;
  std::uint32_t crc = 0;
  for (int k = 0; k < crc_bytes(l.crc); ++k) crc |= static_cast<std::uint32_t>(in.data[l.crc_byte + k]) << (8 * k);
  if (crc != compute_crc(l, in.id, in.data)) return DecodeStatus::kBadCrc;
  const UsedBits used = used_bits(l);
  for (int k = 0; k < l.length; ++k) {
    if ((in.data[k] & ~used.byte[k]) != 0) return DecodeStatus::kBadPadding;
  }
  std::int32_t values[kMaxSignals] = {};
  for (int i = 0; i < l.signal_count; ++i) {
    const Signal& s = l.signals[i];
    const std::uint32_t bits = get_bits(in.data, s.start_bit, s.length);
    values[i] = s.is_signed ? sign_extend(bits, s.length) : static_cast<std::int32_t>(bits);
    if (!in_range(s, values[i])) return DecodeStatus::kOutOfRange;
  }
  for (int i = 0; i < l.signal_count; ++i) raw[i] = values[i];
  return DecodeStatus::kOk;
}

}  // namespace flex::protocol
