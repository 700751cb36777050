// The board's parameters (torque loop and supervision) as one record of bytes: what a board keeps in flash
// (firmware/config_store.hpp) and what its configuration CRC is computed over, so that the node,
// computing the same record from ROBOT.yaml, can tell whether a board runs exactly the robot's
// configuration. Every field of kTorqueLoopFields in the list's order, as IEEE-754 binary64,
// little-endian: exact (the board's parameters are doubles) and the same on every host.
#pragma once

#include <cstddef>
#include <cstdint>

#include "flex/common/joint_params.hpp"

namespace flex {

inline constexpr std::uint16_t kJointParamsRecordFormat = 2;  // a new field or encoding: a new format (2: the supervision limits)
inline constexpr int kJointParamsRecordBytes = kTorqueLoopFieldCount * 8;

void write_params_record(const TorqueLoopParams& params, std::uint8_t (&out)[kJointParamsRecordBytes]);

// The parameters of a record read back, validated: ok() and out filled, or why not (a record of
// another length or format; a value the rules refuse: that rule and its field), out untouched.
struct ParamsRecordCheck {
  bool known_format = false;  // this format and its length
  ParamCheck params{};
  constexpr bool ok() const { return known_format && params.ok(); }
};
ParamsRecordCheck read_params_record(const std::uint8_t* record, std::size_t bytes, std::uint16_t format, TorqueLoopParams& out);

// CRC-32P4 (protocol/crc.hpp) of the record: the board's configuration CRC.
std::uint32_t params_record_crc(const TorqueLoopParams& params);

// Every field rounded to IEEE-754 binary32: the set a board holds once it was written over the
// bus (parameter frames carry binary32), from which the node predicts the board's CRC.
TorqueLoopParams as_binary32(const TorqueLoopParams& params);

}  // namespace flex
