#include "flex/trace/decode.hpp"

#include <bit>
#include <cmath>
#include <cstdio>

#include "flex/io/numbers.hpp"
#include "flex/protocol/messages.hpp"

namespace flex::trace {

namespace {

std::string instance_name(const protocol::Layout& l, int instance, int joints) {
  std::string name = l.name;
  if (protocol::instances(l, joints) > 1 || l.per_joint) name += "_" + std::to_string(instance);
  return name;
}

// First column of each (layout, instance) in the CSV, after t_s.
struct ColumnMap {
  explicit ColumnMap(int joints) {
    for (const protocol::Layout* l : protocol::kAllLayouts) {
      const int count = protocol::instances(*l, joints);
      for (int k = 1; k <= count; ++k) {
        first[{l, k}] = names.size();
        for (int s = 0; s < l->signal_count; ++s) names.push_back(instance_name(*l, k, joints) + "." + l->signals[s].name);
      }
    }
  }
  std::map<std::pair<const protocol::Layout*, int>, std::size_t> first;
  std::vector<std::string> names;
};

double physical(const protocol::Signal& s, std::int32_t raw) {
  if (s.is_float) return static_cast<double>(std::bit_cast<float>(raw));
  return std::ldexp(static_cast<double>(raw), -s.frac_bits);
}

}  // namespace

std::vector<std::string> signal_columns(int joints) { return ColumnMap(joints).names; }

DecodeSummary decode_frames(const std::vector<TraceFrame>& frames, int joints,
                            const std::function<void(const DecodedFrame&)>& accepted) {
  const ColumnMap map(joints);
  DecodeSummary s;
  s.columns = map.names.size() + 1;
  for (const TraceFrame& f : frames) {
    ++s.frames;
    if (f.remote || f.error || f.extended) {
      ++s.not_protocol;
      continue;
    }
    int joint = 0;
    const protocol::Layout* l = protocol::layout_for_id(f.id, joint);
    if (l == nullptr) {
      ++s.unknown;
      ++s.unknown_ids[f.id];
      continue;
    }
    std::int32_t raw[protocol::kMaxSignals];
    const protocol::DecodeStatus st = protocol::decode_raw(*l, joint, f.frame, raw);
    if (st != protocol::DecodeStatus::kOk) {
      ++s.rejected;
      ++s.rejected_by_reason[protocol::describe(st)];
      continue;
    }
    ++s.accepted;
    const int instance = l->per_joint ? joint : 1;
    ++s.accepted_by_frame[instance_name(*l, instance, joints)];
    const auto it = map.first.find({l, instance});
    if (it == map.first.end()) continue;  // an instance beyond the configured joints
    double values[protocol::kMaxSignals];
    for (int k = 0; k < l->signal_count; ++k) values[k] = physical(l->signals[k], raw[k]);
    accepted(DecodedFrame{f, it->second, l->signal_count, values});
  }
  return s;
}

DecodeSummary decode_trace(const std::vector<TraceFrame>& frames, std::ostream* csv, int joints) {
  if (csv == nullptr) return decode_frames(frames, joints, [](const DecodedFrame&) {});
  const std::vector<std::string> names = signal_columns(joints);
  *csv << "t_s";
  for (const auto& n : names) *csv << "," << n;
  *csv << "\n";
  std::vector<std::string> row(names.size());
  return decode_frames(frames, joints, [&](const DecodedFrame& d) {
    for (auto& cell : row) cell.clear();
    for (int k = 0; k < d.count; ++k) row[d.first_column + static_cast<std::size_t>(k)] = io::format_double(d.values[k]);  // reads back exactly
    char t[40];
    std::snprintf(t, sizeof t, "%lld.%09lld", static_cast<long long>(d.frame.t_ns / 1000000000LL),
                  static_cast<long long>(d.frame.t_ns % 1000000000LL));
    *csv << t;
    for (const auto& cell : row) *csv << "," << cell;
    *csv << "\n";
  });
}

SignalTable decode_signals(const std::vector<TraceFrame>& frames, int joints) {
  SignalTable table;
  table.names = signal_columns(joints);
  table.t_ns.resize(table.names.size());
  table.values.resize(table.names.size());
  table.summary = decode_frames(frames, joints, [&](const DecodedFrame& d) {
    for (int k = 0; k < d.count; ++k) {
      const std::size_t c = d.first_column + static_cast<std::size_t>(k);
      table.t_ns[c].push_back(d.frame.t_ns);
      table.values[c].push_back(d.values[k]);
    }
  });
  return table;
}

}  // namespace flex::trace
