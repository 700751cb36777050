// The node's side of a firmware update (firmware/updater.hpp) over a BoardLink: each board told
// the image's size (it erases its other slot), the image sent once to all of them as boot data
// (multicast, paced at the boards' flash speed), each board asked where it stands and the rest
// resent from the earliest gap, the transfer's CRC checked by each, and the verified ones started.
// A board that fails stays in its bootloader with its old image, and can be flashed again.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "flex/boards/board_link.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::boards {

struct FlashOptions {
  // The boot data frames: 64-byte FD (56 image bytes each), or 8-byte classic (5 each).
  bool classic = false;
  // Between two boot data frames: the board programs a frame's 7 double words in that time
  // (90.8 us each at most, DS12288), so that its receive ring never overflows.
  double frame_interval_s = 7 * 90.8e-6;
  // Classic: a frame programs one double word at most, so the bus sets the pace: an 8-byte
  // frame is at most 135 bits with stuffing (ISO 11898-1), 135 us at 1 Mbit/s, and 150 us
  // leaves the node's own frames room.
  double classic_frame_interval_s = 150e-6;
  double answer_timeout_s = 0.2;
  double erase_timeout_s = 5.0;  // a slot's erase: 16 pages of 24.5 ms at most for 32 KiB
  double status_poll_s = 0.01;   // while the boards erase, or reset into their bootloader
  double reset_timeout_s = 2.0;  // from the application's yes to its bootloader's first answer
  // Data passes: the first, then a resend from the earliest byte a board still needs, as long as
  // each pass moves some board on (two that do not: given up).
  int max_passes = 64;
  bool start = true;             // start the verified image (kStart)
  // During a data pass, the receiving boards asked where they stand every this many frames (not
  // waited for: the progress; classic: 8 times as many), and 0: only at the pass's end.
  int status_every_frames = 64;
  // Called with each board's bytes received after every status (a progress bar per board).
  std::function<void(int joint, std::uint32_t received, std::uint32_t size)> progress;
};

struct BoardFlashResult {
  int joint = 0;
  bool ok = false;  // verified (and started if asked)
  protocol::BootPhase phase = protocol::BootPhase::kIdle;
  std::uint8_t detail = 0;
  std::uint32_t received = 0;
  std::string message;  // why not, by name
};

struct FlashReport {
  std::vector<BoardFlashResult> boards;
  double elapsed_s = 0.0;                  // on the link's clock, begin to start
  std::uint64_t data_frames = 0, resent_frames = 0;  // boot data sent, and of those a resend
  int passes = 0;
  bool all_ok() const;
};

// The text of a board's refusal or failure (a BootStatus detail in its phase).
std::string boot_detail_text(protocol::BootPhase phase, std::uint8_t detail);

FlashReport flash_image(BoardLink& link, const std::vector<int>& joints, const std::vector<std::uint8_t>& image,
                        const FlashOptions& options = {});

}  // namespace flex::boards
