// The protocol's DBC (Vector CAN database) text, written from the layout tables of
// flex/protocol/messages.hpp: one message per identifier (per-joint frames once per joint), every
// signal with its bit position, sign, factor 2^-frac and range, the E2E CRC as a signal, FD frames
// marked by the VFrameFormat attribute; comments that state each message's E2E CRC completely
// (parameters, bytes and order, position; flex/protocol/crc.hpp) and its alive counter; VAL_
// tables of every enumerated signal from flex/protocol/value_names.hpp. `flexctl dbc` prints
// it; common/protocol/flexjoint.dbc is its output, and tests/unit/test_protocol_dbc.cpp parses that file and compares it to the tables.
#pragma once

#include <string>

namespace flex::canbus {

std::string protocol_dbc(int joints);

}  // namespace flex::canbus
