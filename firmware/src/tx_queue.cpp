#include "flex/firmware/tx_queue.hpp"

#include "flex/protocol/joint_heartbeat.hpp"

namespace flex::fw {

// The frames a tick must send whatever else it has to say. At most one emergency a tick (it
// enters the safe stop, which nothing re-enters within the tick), two state halves (classic) and
// one heartbeat.
constexpr int kMaxUrgentFrames = 4;
static_assert(TxQueue::kFrames >= kMaxUrgentFrames, "the urgent frames must fit a tick's slots");

bool TxQueue::urgent(std::uint32_t id) const {
  using namespace protocol;
  return id == frame_id(kEmergencyLayout, joint_) || id == frame_id(kStateLayout, joint_) ||
         id == frame_id(kStateALayout, joint_) || id == frame_id(kStateBLayout, joint_) ||
         id == frame_id(kJointHeartbeatLayout, joint_);
}

void TxQueue::count_dropped(std::uint32_t frames) {
  const std::uint32_t room = protocol::kMaxFramesDropped - dropped_;
  dropped_ += frames < room ? frames : room;
}

protocol::CanFrame* TxQueue::slot(std::uint32_t id) {
  if (count_ < kFrames) return &frames_[count_++];
  count_dropped(1);  // one frame is lost whichever it is
  if (!urgent(id)) return nullptr;  // a reply: the latest one is lost
  // An urgent frame takes the latest reply's slot; the frames after it keep their order.
  int k = kFrames - 1;
  while (k >= 0 && urgent(frames_[k].id)) --k;
  if (k < 0) return nullptr;  // every slot urgent already: this one is the frame lost
  for (; k < kFrames - 1; ++k) frames_[k] = frames_[k + 1];
  return &frames_[kFrames - 1];
}

}  // namespace flex::fw
