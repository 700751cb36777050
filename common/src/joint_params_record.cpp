#include "flex/common/joint_params_record.hpp"

#include <bit>

#include "flex/protocol/crc.hpp"

namespace flex {

namespace {

// Field i of the record: its binary64, little-endian.
void field_bytes(const TorqueLoopParams& params, int i, std::uint8_t* out) {
  const auto bits = std::bit_cast<std::uint64_t>(params.*(kTorqueLoopFields[i].member));
  for (int b = 0; b < 8; ++b) out[b] = static_cast<std::uint8_t>(bits >> (8 * b));
}

}  // namespace

void write_params_record(const TorqueLoopParams& params, std::uint8_t (&out)[kJointParamsRecordBytes]) {
  for (int i = 0; i < kTorqueLoopFieldCount; ++i) field_bytes(params, i, out + 8 * i);
}

ParamsRecordCheck read_params_record(const std::uint8_t* record, std::size_t bytes, std::uint16_t format, TorqueLoopParams& out) {
  if (format != kJointParamsRecordFormat || bytes != static_cast<std::size_t>(kJointParamsRecordBytes)) return {};
  TorqueLoopParams p;
  for (int i = 0; i < kTorqueLoopFieldCount; ++i) {
    std::uint64_t bits = 0;
    for (int b = 0; b < 8; ++b) bits |= std::uint64_t{record[8 * i + b]} << (8 * b);
    p.*(kTorqueLoopFields[i].member) = std::bit_cast<double>(bits);
  }
  const ParamCheck check = validate(p);
  if (check.ok()) out = p;
  return {true, check};
}

// Field by field: no record on the stack (a board computes it under JointApp::create).
std::uint32_t params_record_crc(const TorqueLoopParams& params) {
  protocol::Crc32P4 crc;
  for (int i = 0; i < kTorqueLoopFieldCount; ++i) {
    std::uint8_t field[8];
    field_bytes(params, i, field);
    crc.add(field, sizeof field);
  }
  return crc.value();
}

TorqueLoopParams as_binary32(const TorqueLoopParams& params) {
  TorqueLoopParams w = params;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) w.*(f.member) = static_cast<double>(static_cast<float>(params.*(f.member)));
  return w;
}

}  // namespace flex
