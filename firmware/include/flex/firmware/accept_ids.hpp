// The CAN identifiers a joint board takes from the bus: every layout from the node to the joints
// (protocol::kAllLayouts), for this board's joint; a CAN controller's acceptance filter holds them
// (hal/stm32g474/fdcan.hpp's standard filters, the AN386 runtime's stand-in for one). The
// application takes every one but the boot data, which only a bootloader takes. Built from the
// layouts at compile time, so that a new layout from the node reaches every filter, and without
// linking the layouts' names and signals into an image.
#pragma once

#include <cstdint>

#include "flex/protocol/messages.hpp"

namespace flex::fw {

// One identifier: its base, plus the joint number when per_joint.
struct AcceptId {
  std::uint16_t base = 0;
  bool per_joint = false;
  bool boot_data = false;  // a bootloader's only
};

inline constexpr int kMaxAcceptIds = 16;

struct AcceptList {
  AcceptId ids[kMaxAcceptIds]{};
  int count = 0;
};

namespace detail {

constexpr AcceptList build_accept_list() {
  using namespace protocol;
  AcceptList list;
  for (const Layout* l : kAllLayouts) {
    if (l->direction != Direction::kNodeToJoint) continue;
    // By identifier, not by address: GCC does not take a comparison of two objects' addresses as a
    // constant under -fsanitize=address.
    const auto same = [l](const Layout& other) { return l->base_id == other.base_id && l->per_joint == other.per_joint; };
    if (same(kCommandPartLayout)) {  // numbered by joint group (1 ... 3), not by joint: all three
      for (int group = 1; group <= 3; ++group) list.ids[list.count++] = {static_cast<std::uint16_t>(frame_id(*l, group)), false, false};
      continue;
    }
    const bool boot_data = same(kBootDataLayout) || same(kBootDataClassicLayout);
    list.ids[list.count++] = {l->base_id, l->per_joint, boot_data};
  }
  return list;
}

}  // namespace detail

inline constexpr AcceptList kAcceptList = detail::build_accept_list();
static_assert(kAcceptList.count <= kMaxAcceptIds);

constexpr std::uint16_t accept_id(const AcceptId& a, int joint) {
  return static_cast<std::uint16_t>(a.per_joint ? a.base + joint : a.base);
}

// Whether a board of this joint takes the frame (bootloader: the boot data too).
constexpr bool accepts(std::uint32_t id, int joint, bool bootloader) {
  for (int i = 0; i < kAcceptList.count; ++i) {
    const AcceptId& a = kAcceptList.ids[i];
    if ((bootloader || !a.boot_data) && id == accept_id(a, joint)) return true;
  }
  return false;
}

// The identifiers themselves, for a controller's filter list: how many written into out.
constexpr int accept_ids(int joint, bool bootloader, std::uint16_t (&out)[kMaxAcceptIds]) {
  int n = 0;
  for (int i = 0; i < kAcceptList.count; ++i) {
    if (bootloader || !kAcceptList.ids[i].boot_data) out[n++] = accept_id(kAcceptList.ids[i], joint);
  }
  return n;
}

}  // namespace flex::fw
