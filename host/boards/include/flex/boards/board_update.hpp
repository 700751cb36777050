// A firmware update of boards in an arm (flexctl flash): the image checked here as far as it can
// be without the robot's key, every board asked who it is and where it stands, refused whole
// (nothing sent that changes a board) unless each is disabled with its brake on (ready or boot,
// or already in its bootloader) and of the image's hardware; then the image flashed to all of
// them at once (board_flasher.hpp), the failures flashed again, and each board's identity read
// once its new image runs: the versions and configuration CRCs before and after.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "flex/boards/board_client.hpp"
#include "flex/boards/board_flasher.hpp"
#include "flex/boot/image_header.hpp"

namespace flex::boards {

struct UpdateOptions {
  BoardClientOptions client{};
  FlashOptions flash{};
  // Flashing again the boards that failed for the transfer (frames lost, the transfer CRC, a
  // board that went silent); an image a board refuses on its own checks is not sent again.
  int retries = 2;
  double boot_timeout_s = 5.0;  // from the start to the new image's identity
};

struct BoardUpdate {
  int joint = 0;
  bool ok = false;  // flashed, verified, started, and reporting the image's version
  int attempts = 0;
  std::string message;
  std::optional<BoardIdentityReport> before;  // none: the board was in its bootloader
  std::optional<BoardIdentityReport> after;   // none: its new image did not answer
};

struct UpdateReport {
  boot::ImageInfo image{};
  std::vector<BoardUpdate> boards;
  double elapsed_s = 0.0;  // on the link's clock: the first query to the last identity
  std::uint64_t data_frames = 0, resent_frames = 0;
  bool all_ok() const;
};

// Throws BoardError when the image cannot be flashed (named: not an image, unsigned, corrupted)
// or a board may not be (enabled, absent, another hardware): nothing is sent then but queries.
// joints empty: every board on the bus.
UpdateReport update_boards(BoardLink& link, std::vector<int> joints, const std::vector<std::uint8_t>& image,
                           const UpdateOptions& options = {});
// The same firmware linked for each slot (a board updates the slot it does not run: it refuses an
// image linked for the other one at its first frame, kWrongSlot): each board gets the first image
// it takes, the boards that refused one the next. The images must be one firmware (hardware,
// version and build id alike) for different slots.
UpdateReport update_boards(BoardLink& link, std::vector<int> joints, const std::vector<std::vector<std::uint8_t>>& images,
                           const UpdateOptions& options = {});

// What the host can check of an image without the robot's key: kBadTag when all else is valid
// (the tag is for the board to verify), else the first thing wrong; info as check_image fills it.
boot::ImageCheck precheck_image(const std::vector<std::uint8_t>& image, boot::ImageInfo& info);

}  // namespace flex::boards
