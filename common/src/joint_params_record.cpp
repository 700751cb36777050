#include "flex/common/joint_params_record.hpp"

#include <bit>

#include "flex/protocol/crc.hpp"

namespace flex {

void write_params_record(const TorqueLoopParams& params, std::uint8_t (&out)[kJointParamsRecordBytes]) {
  for (int i = 0; i < kTorqueLoopFieldCount; ++i) {
    const auto bits = std::bit_cast<std::uint64_t>(params.*(kTorqueLoopFields[i].member));
    for (int b = 0; b < 8; ++b) out[8 * i + b] = static_cast<std::uint8_t>(bits >> (8 * b));
  }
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

std::uint32_t params_record_crc(const TorqueLoopParams& params) {
  std::uint8_t record[kJointParamsRecordBytes];
  write_params_record(params, record);
  protocol::Crc32P4 crc;
  crc.add(record, sizeof record);
  return crc.value();
}

TorqueLoopParams as_binary32(const TorqueLoopParams& params) {
  TorqueLoopParams w = params;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) w.*(f.member) = static_cast<double>(static_cast<float>(params.*(f.member)));
  return w;
}

}  // namespace flex
