// The flash of the virtual robot's boards (flexctl virtual-robot --flash-dir): one file per joint
// (hal/sim/file_flash.hpp) laid out as a joint board's flash: the parameter record's two pages,
// the boot record's two, then two application slots. Each board's bootloader (fw::Updater, with
// the robot's key) takes over when its application accepts an update's begin (motor off, brake
// on): from the next tick the application is silent and the bootloader takes the boot frames,
// erases a page per tick and answers. A verified image started resets the board: it powers up
// with the image its boot record names (the version it reports is that image's) and confirms it
// after running confirm_after_s without a fault; an image never confirmed is left at the next
// power-up (fw::Updater::decide_boot). The virtual board runs the host's build of the firmware
// whatever image it holds: the update's protocol, flash and boot record are real, the code is not
// swapped. No image in either slot: the board's own (the project's version).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flex/common/joint_params.hpp"
#include "flex/firmware/joint_config.hpp"
#include "flex/firmware/params_storage.hpp"
#include "flex/firmware/updater.hpp"
#include "flex/hal/sim/file_flash.hpp"
#include "flex/protocol/can_frame.hpp"

namespace flex::closedloop {

class ClosedLoop;

class VirtualBoardFlash {
 public:
  static constexpr std::uint32_t kParamsPage = 0, kBootRecordPage = 2, kFirstSlotPage = 4;
  static constexpr std::uint32_t kSlotPages = 64;  // 128 KiB each: a G474 application's size
  static constexpr std::uint32_t kPages = kFirstSlotPage + 2 * kSlotPages;
  // The slots, without addresses (a virtual board runs no code from them: any image's link
  // address is taken); body_addresses: as a real board's, for the tests of a board that refuses
  // an image linked for its other slot.
  static fw::SlotLayout layout(const std::uint32_t (&body_addresses)[2] = {0, 0});

  // dir empty: the boards keep nothing (storage and identity give nullptr and the built-in identity).
  // key: the robot's (flexctl image keygen); empty: every image is refused (no key provisioned).
  VirtualBoardFlash(std::string dir, std::vector<std::uint8_t> key, double confirm_after_s = 1.0,
                    const std::uint32_t (&body_addresses)[2] = {0, 0});
  ~VirtualBoardFlash();

  // As ClosedLoopOptions::board_storage: the parameter record, and params replaced by the set saved.
  fw::ParamsStorage* storage(int joint, TorqueLoopParams& params);
  // As ClosedLoopOptions::board_identity, once per power-up of the board: the boot decision taken.
  fw::BoardIdentity identity(int joint);
  // After each tick of the loop with the frames that arrived in it: the bootloaders' answers into
  // tx (at most max), their number returned.
  int tick(ClosedLoop& loop, const protocol::CanFrame* rx, int count, protocol::CanFrame* tx, int max);

  bool in_bootloader(int joint) const;
  const std::string& path(int joint);

 private:
  using Updater = fw::Updater<hal::sim::FileFlash>;
  struct Board {
    std::unique_ptr<hal::sim::FileFlash> flash;
    std::unique_ptr<fw::FlashParamsStorage<hal::sim::FileFlash>> params;
    std::optional<Updater> updater;
    bool bootloader = false;
    bool on_trial = false;
    std::uint64_t healthy_ticks = 0;
  };
  Board* board(int joint);  // opened on first use; nullptr without a directory
  std::string dir_;
  std::vector<std::uint8_t> key_;
  fw::SlotLayout layout_;
  double confirm_after_s_;
  std::vector<std::unique_ptr<Board>> boards_;  // by joint - 1
};

}  // namespace flex::closedloop
