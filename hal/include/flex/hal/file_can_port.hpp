// A CAN port on two byte streams of frame records (flex/protocol/frame_record.hpp): the joint
// board's port where the board has no CAN controller (QEMU's MPS2) and the host's bit-exact
// vectors (firmware/board_io.hpp's can_rx and can_tx files).
#pragma once

#include <cstdint>

#include "flex/protocol/frame_record.hpp"

namespace flex::hal {

// A CAN port on two byte streams: receive() hands the next tick's group of can_rx to the board's
// receive ring one frame at a time (what the CAN receive interrupt does on a board), end_tick()
// writes the board's transmit queue as one can_tx group and empties it. On the M4 the streams are
// semihosting files (the board has no CAN controller in QEMU), on the host stdio files.
template <typename Source, typename Sink>
class FileCanPort {
 public:
  FileCanPort(Source& rx, Sink& tx) : rx_(rx), tx_(tx) {}
  // The frames of one tick, each handed to deliver(const CanFrame&) (the board's receive ring, or
  // a controller's mailbox); -1 and status() set at the end of the stream or on a bad record.
  template <typename Deliver>
  int receive(Deliver&& deliver) {
    std::uint8_t count = 0;
    if (rx_.read(&count, 1) != 1) return fail(protocol::FrameStreamStatus::kTruncated);
    if (count > protocol::kMaxFrameRecordsPerTick) return fail(protocol::FrameStreamStatus::kTooManyFrames);
    for (int i = 0; i < count; ++i) {
      std::uint8_t header[protocol::kFrameRecordHeaderBytes];
      if (rx_.read(header, protocol::kFrameRecordHeaderBytes) != protocol::kFrameRecordHeaderBytes ||
          !protocol::decode_frame_record_header(header, frame_) || rx_.read(frame_.data, frame_.len) != frame_.len) {
        return fail(protocol::FrameStreamStatus::kBadFrame);
      }
      deliver(frame_);
    }
    return count;
  }
  // The board's transmit queue (size(), at(i), clear(): fw::TxQueue) as one can_tx group, emptied.
  template <typename Queue>
  bool end_tick(Queue& tx) {
    const auto n = static_cast<std::uint8_t>(tx.size());
    bool ok = tx_.write(&n, 1);
    for (int i = 0; ok && i < tx.size(); ++i) {
      std::uint8_t record[protocol::kMaxFrameRecordBytes];
      ok = tx_.write(record, protocol::encode_frame_record(tx.at(i), record));
    }
    tx.clear();
    if (!ok) status_ = protocol::FrameStreamStatus::kWriteFailed;
    return ok;
  }
  protocol::FrameStreamStatus status() const { return status_; }

 private:
  int fail(protocol::FrameStreamStatus s) {
    status_ = s;
    return -1;
  }
  Source& rx_;
  Sink& tx_;
  protocol::CanFrame frame_{};
  protocol::FrameStreamStatus status_ = protocol::FrameStreamStatus::kOk;
};

}  // namespace flex::hal
