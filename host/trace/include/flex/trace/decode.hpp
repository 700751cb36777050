// A trace decoded by the protocol (flex/protocol): every frame checked as the boards and the node
// check it (length, CRC, padding, ranges), and its signals in SI units. The wide CSV has t_s (the
// trace's timestamps) and then one column per signal of every frame instance, named
// <frame>[_<joint or group>].<signal> (e.g. state_3.theta, command.u_5, command_part_2.u_b); each
// row is one accepted frame with its own signals filled, the others empty. Every number is the
// shortest text that reads back to the same double (io::format_double): raw * 2^-frac is exact
// in a double for every signal, so a reader recovers each raw value bit for bit, 32-bit signals
// included; t_s is the timestamp's nanoseconds written out in full.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "flex/trace/candump_log.hpp"

namespace flex::trace {

struct DecodeSummary {
  std::uint64_t frames = 0, accepted = 0, rejected = 0, unknown = 0, not_protocol = 0;  // not_protocol: RTR, error, 29-bit
  std::map<std::uint32_t, std::uint64_t> unknown_ids;  // identifier -> frames
  std::map<std::string, std::uint64_t> rejected_by_reason;
  std::map<std::string, std::uint64_t> accepted_by_frame;
  std::size_t columns = 0;
};

// The CSV's column names after t_s, in order.
std::vector<std::string> signal_columns(int joints = 7);

// One accepted frame's signals in SI units: their columns are signal_columns()[first_column +
// k] for k < count (empty count: an instance beyond the configured joints, counted but not named).
struct DecodedFrame {
  const TraceFrame& frame;
  std::size_t first_column = 0;
  int count = 0;
  const double* values = nullptr;
};

// Decodes frames and hands each accepted one to `accepted`. Never throws on frame content.
DecodeSummary decode_frames(const std::vector<TraceFrame>& frames, int joints,
                            const std::function<void(const DecodedFrame&)>& accepted);

// Decodes frames; writes the CSV to csv if given. Never throws on frame content.
DecodeSummary decode_trace(const std::vector<TraceFrame>& frames, std::ostream* csv, int joints = 7);

// The signals by column: for each of signal_columns(), the timestamps of the frames that carried
// it and its values (what the CSV's column holds, without the empty cells).
struct SignalTable {
  std::vector<std::string> names;                 // signal_columns(joints)
  std::vector<std::vector<std::int64_t>> t_ns;    // per column
  std::vector<std::vector<double>> values;        // per column, beside t_ns
  DecodeSummary summary;
};
SignalTable decode_signals(const std::vector<TraceFrame>& frames, int joints = 7);

}  // namespace flex::trace
