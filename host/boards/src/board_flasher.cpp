#include "flex/boards/board_flasher.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "flex/boot/image_header.hpp"
#include "flex/protocol/crc.hpp"

namespace flex::boards {

namespace {

using protocol::BootOp;
using protocol::BootPhase;

constexpr int kMaxFrames = 64;

class Session {
 public:
  Session(BoardLink& link, const std::vector<int>& joints, const FlashOptions& o) : link_(link), options_(o) {
    for (const int j : joints) status_[j] = {};
  }

  // Sends op to each of joints and waits for every answer (asked again up to twice).
  void command(const std::vector<int>& joints, BootOp op, std::uint32_t value) {
    std::vector<int> missing = joints;
    // One counter for the command and its repeats: a board that took it and whose answer was
    // lost answers a repeat without doing it again (firmware/updater.hpp).
    const std::uint8_t counter = counter_++;
    polls_.erase(counter);  // the 8-bit counter came round: now a command's
    for (int attempt = 0; attempt < 3 && !missing.empty(); ++attempt) {
      for (const int j : missing) {
        answered_[j] = false;
        asked_[j] = counter;
        link_.send(protocol::encode_boot_command({op, value, counter}, j));
      }
      const double until = link_.now_s() + options_.answer_timeout_s;
      while (link_.now_s() < until && std::any_of(missing.begin(), missing.end(), [&](int j) { return !answered_[j]; })) {
        drain(until - link_.now_s());
      }
      std::vector<int> still;
      for (const int j : missing) {
        if (!answered_[j]) still.push_back(j);
      }
      missing = still;
    }
    for (const int j : missing) silent_[j] = true;
  }

  // Asks joints where they stand without waiting: their answers are taken as they come.
  // Their answers only feed the progress (one may come after the next command was sent).
  void poll(const std::vector<int>& joints) {
    const std::uint8_t counter = counter_++;
    polls_[counter] = true;
    for (const int j : joints) link_.send(protocol::encode_boot_command({BootOp::kStatus, 0, counter}, j));
  }

  // Takes what arrived within timeout_s (the first frame ends the wait).
  void drain(double timeout_s) {
    protocol::CanFrame rx[kMaxFrames];
    const int n = link_.receive(rx, kMaxFrames, timeout_s);
    for (int i = 0; i < n; ++i) {
      const protocol::NodeInbox::Message m = inbox_.receive(rx[i]);
      // The answer to this session's last command to the board (an older one, still queued, is not).
      if (m.kind != protocol::NodeInbox::Kind::kBootStatus || status_.count(m.joint) == 0) continue;
      if (polls_.count(m.boot.counter) != 0) {
        if (options_.progress && m.boot.phase == BootPhase::kReceiving) options_.progress(m.joint, m.boot.received, size_);
        continue;
      }
      if (asked_.count(m.joint) == 0 || asked_[m.joint] != m.boot.counter) continue;
      status_[m.joint] = m.boot;
      answered_[m.joint] = true;
      if (options_.progress) options_.progress(m.joint, m.boot.received, size_);
    }
  }

  // Waits until now + dt on the link's clock, taking frames meanwhile.
  void wait(double dt) {
    const double until = link_.now_s() + dt;
    while (link_.now_s() < until) drain(until - link_.now_s());
  }

  std::vector<int> in(BootPhase phase) const {
    std::vector<int> out;
    for (const auto& [j, s] : status_) {
      if (s.phase == phase && silent_.count(j) == 0) out.push_back(j);
    }
    return out;
  }

  BoardLink& link_;
  const FlashOptions& options_;
  protocol::NodeInbox inbox_{protocol::kMaxJoints, false};
  std::map<int, protocol::BootStatusMsg> status_;
  std::map<int, bool> answered_, silent_;
  std::map<int, std::uint8_t> asked_;  // the counter of the last command to each board
  std::map<std::uint8_t, bool> polls_;  // the counters of the progress polls
  std::uint32_t size_ = 0;
  std::uint8_t counter_ = 0;
};

// The boot data frame that carries the image from offset (a multiple of the frame's bytes).
protocol::CanFrame boot_data_frame(const std::vector<std::uint8_t>& image, std::uint32_t offset, bool classic) {
  const auto byte = [&](std::uint32_t i) -> std::uint8_t { return offset + i < image.size() ? image[offset + i] : 0xFF; };
  if (classic) {
    protocol::BootDataClassicMsg d;
    d.index = static_cast<std::uint16_t>(offset / protocol::kBootDataClassicBytes);
    for (int i = 0; i < protocol::kBootDataClassicBytes; ++i) d.data[i] = byte(static_cast<std::uint32_t>(i));
    return protocol::encode_boot_data_classic(d);
  }
  protocol::BootDataMsg d;
  d.offset = offset;
  for (int i = 0; i < protocol::kBootDataBytes; ++i) d.data[i] = byte(static_cast<std::uint32_t>(i));
  return protocol::encode_boot_data(d);
}

std::uint32_t crc32p4(const std::vector<std::uint8_t>& image) {
  protocol::Crc32P4 c;
  c.add(image.data(), image.size());
  return c.value();
}

}  // namespace

bool FlashReport::all_ok() const {
  return !boards.empty() && std::all_of(boards.begin(), boards.end(), [](const BoardFlashResult& b) { return b.ok; });
}

std::string boot_detail_text(BootPhase phase, std::uint8_t detail) {
  switch (phase) {
    case BootPhase::kRefused:
      if (detail == protocol::kBootDetailTransferCrc) return "the image arrived corrupted (its transfer CRC differs)";
      return boot::describe(static_cast<boot::ImageCheck>(detail));
    case BootPhase::kFailed:
      if (detail == protocol::kBootDetailOutOfOrder) return "the board took a command out of order (its update was interrupted)";
      return "the board's flash refused (status " + std::to_string(detail) + ")";
    case BootPhase::kIdle: return "in its bootloader, no update under way";
    case BootPhase::kErasing: return "still erasing";
    case BootPhase::kReceiving: return "the image did not arrive whole";
    case BootPhase::kVerified: return "verified";
    case BootPhase::kApplication:
      if (detail == 1) return "reset into its bootloader, which did not answer";
      return "refused: the joint is enabled, stopping or in fault (an update starts only with the motor off and the brake on)";
  }
  return "unknown phase";
}

FlashReport flash_image(BoardLink& link, const std::vector<int>& joints, const std::vector<std::uint8_t>& image, const FlashOptions& o) {
  FlashReport report;
  Session s(link, joints, o);
  const auto size = static_cast<std::uint32_t>(image.size());
  if (o.classic && image.size() > std::size_t{65536} * protocol::kBootDataClassicBytes) {
    throw std::invalid_argument("an image of " + std::to_string(image.size()) + " bytes: classic boot data addresses 320 KiB at most");
  }
  s.size_ = size;
  const double t0 = link.now_s();
  // What the bus still holds from before (another session's answers) is not this session's.
  for (protocol::CanFrame stale[kMaxFrames]; link.receive(stale, kMaxFrames, 0.0) > 0;) {
  }
  s.command(joints, BootOp::kBegin, size);
  // Boards that answered from their application and took the begin reset into their bootloader:
  // asked again until it answers. One that refused (enabled) keeps its answer: its update ends.
  for (double waited = 0.0; waited < o.reset_timeout_s; waited += o.status_poll_s) {
    std::vector<int> resetting;
    for (const int j : s.in(BootPhase::kApplication)) {
      if (s.status_[j].detail == 1) resetting.push_back(j);
    }
    if (resetting.empty()) break;
    s.wait(o.status_poll_s);
    s.command(resetting, BootOp::kBegin, size);
  }
  // The erase: each board says when it is done (its status unasked), or is asked.
  for (double waited = 0.0; !s.in(BootPhase::kErasing).empty() && waited < o.erase_timeout_s; waited += o.status_poll_s) {
    s.wait(o.status_poll_s);
    s.command(s.in(BootPhase::kErasing), BootOp::kStatus, 0);
  }
  // The data, from the earliest byte any receiving board still needs; boards ahead ignore it.
  std::uint32_t reached = 0;  // the earliest board's bytes after the last pass
  for (int pass = 0, idle = 0; pass < o.max_passes && idle < 2; ++pass) {
    const std::vector<int> receiving = s.in(BootPhase::kReceiving);
    std::uint32_t from = size;
    for (const int j : receiving) from = std::min(from, s.status_[j].received);
    if (receiving.empty() || from >= size) break;
    idle = pass > 0 && from <= reached ? idle + 1 : 0;  // a pass that moved no board on: the link is lost
    reached = from;
    ++report.passes;
    const std::uint32_t per_frame = o.classic ? protocol::kBootDataClassicBytes : protocol::kBootDataBytes;
    const double interval_s = o.classic ? o.classic_frame_interval_s : o.frame_interval_s;
    // A poll's commands and answers need bus time that the classic pace leaves only every few
    // hundred frames (15 us a frame); FD's pace is the flash's, with time to spare on the bus.
    const std::uint64_t every = static_cast<std::uint64_t>(o.status_every_frames) * (o.classic ? 8 : 1);
    for (std::uint32_t offset = from - from % per_frame; offset < size; offset += per_frame) {
      link.send(boot_data_frame(image, offset, o.classic));
      ++report.data_frames;
      if (pass > 0) ++report.resent_frames;
      if (every > 0 && report.data_frames % every == 0) s.poll(receiving);
      s.wait(interval_s);
    }
    s.wait(o.frame_interval_s);  // the last frame programmed
    s.command(receiving, BootOp::kStatus, 0);
  }
  s.command(s.in(BootPhase::kReceiving), BootOp::kEnd, crc32p4(image));
  if (o.start) s.command(s.in(BootPhase::kVerified), BootOp::kStart, 0);
  report.elapsed_s = link.now_s() - t0;
  for (const int j : joints) {
    BoardFlashResult r;
    r.joint = j;
    const protocol::BootStatusMsg& st = s.status_[j];
    r.phase = st.phase;
    r.detail = st.detail;
    r.received = st.received;
    r.ok = s.silent_.count(j) == 0 && st.phase == BootPhase::kVerified;
    r.message = s.silent_.count(j) != 0 ? "joint " + std::to_string(j) + " did not answer (not in its bootloader?)"
                                        : "joint " + std::to_string(j) + ": " + boot_detail_text(st.phase, st.detail);
    report.boards.push_back(r);
  }
  return report;
}

}  // namespace flex::boards
