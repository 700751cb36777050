#include "flex/canbus/budget.hpp"

#include <stdexcept>

#include "flex/protocol/bus_timing.hpp"
#include "flex/protocol/messages.hpp"

namespace flex::canbus {

namespace {

FrameBudget frame(const protocol::Layout& l, int instance, const BusConfig& bus) {
  FrameBudget f;
  f.name = l.per_joint ? std::string(l.name) + "_" + std::to_string(instance) : std::string(l.name);
  f.id = protocol::frame_id(l, instance);
  f.payload_bytes = l.length;
  f.fd = bus.fd;  // every frame goes out in the bus's format (FD frames with the bit-rate switch)
  f.cyclic = l.timing == protocol::Timing::kCyclic;
  const protocol::FrameBits bits = protocol::worst_case_frame_bits(bus.fd, bus.fd, l.length);
  f.nominal_bits = bits.nominal;
  f.data_bits = bits.data;
  f.worst_case_bits = bits.total();
  f.worst_case_time_s = bits.nominal / bus.nominal_bitrate_bps + bits.data / bus.data_bitrate_bps;
  return f;
}

}  // namespace

Budget bus_budget(const BusConfig& bus, int joints, double cycle_rate_hz) {
  if (joints < 1 || joints > protocol::kMaxJoints) {
    throw std::invalid_argument("bus budget: the protocol carries 1 to " + std::to_string(protocol::kMaxJoints) +
                                " joints, not " + std::to_string(joints));
  }
  if (!(bus.nominal_bitrate_bps > 0) || !(bus.data_bitrate_bps > 0) || !(cycle_rate_hz > 0) || bus.sporadic_reserve_frames < 0 ||
      !(bus.load_limit > 0 && bus.load_limit <= 1)) {
    throw std::invalid_argument("bus budget: bit rates and cycle rate must be > 0, the reserve >= 0, the load limit in (0, 1]");
  }
  Budget b;
  b.bus = bus;
  b.joints = joints;
  b.cycle_rate_hz = cycle_rate_hz;
  const protocol::Layout* largest_sporadic = nullptr;
  for (const protocol::Layout* l : protocol::kAllLayouts) {
    if (l->timing == protocol::Timing::kOffline) continue;  // never sent while a board is enabled (scope uploads)
    if (l->timing == protocol::Timing::kSporadic) {
      if (largest_sporadic == nullptr || l->length > largest_sporadic->length) largest_sporadic = l;
      continue;
    }
    const bool fd_variant = l->fd;
    if (fd_variant != bus.fd) continue;  // the other format's cyclic frames
    for (int i = 1; i <= protocol::instances(*l, joints); ++i) b.frames.push_back(frame(*l, i, bus));
  }
  for (int k = 0; k < bus.sporadic_reserve_frames; ++k) {
    FrameBudget f = frame(*largest_sporadic, 1, bus);
    f.name = "reserve_" + std::to_string(k + 1) + " (largest sporadic: " + largest_sporadic->name + ")";
    b.frames.push_back(f);
  }
  for (const auto& f : b.frames) b.worst_case_bus_time_s += f.worst_case_time_s;
  b.load = b.worst_case_bus_time_s * cycle_rate_hz;
  b.max_rate_hz = 1.0 / b.worst_case_bus_time_s;
  b.max_rate_at_load_limit_hz = bus.load_limit / b.worst_case_bus_time_s;
  return b;
}

}  // namespace flex::canbus
