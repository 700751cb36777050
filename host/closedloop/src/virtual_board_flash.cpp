#include "flex/closedloop/virtual_board_flash.hpp"

#include <filesystem>
#include <iostream>

#include "flex/closedloop/closed_loop.hpp"

namespace flex::closedloop {

namespace {
constexpr std::uint32_t kPageBytes = hal::sim::SimFlash::kG474PageBytes;
}

fw::SlotLayout VirtualBoardFlash::layout(const std::uint32_t (&body_addresses)[2]) {
  fw::SlotLayout l;
  l.body_address[0] = body_addresses[0];
  l.body_address[1] = body_addresses[1];
  l.slot_bytes = kSlotPages * kPageBytes;
  l.slot_offset[0] = kFirstSlotPage * kPageBytes;
  l.slot_offset[1] = l.slot_offset[0] + l.slot_bytes;
  l.boot_record_offset = kBootRecordPage * kPageBytes;
  return l;
}

VirtualBoardFlash::VirtualBoardFlash(std::string dir, std::vector<std::uint8_t> key, double confirm_after_s,
                                     const std::uint32_t (&body_addresses)[2])
    : dir_(std::move(dir)), key_(std::move(key)), layout_(layout(body_addresses)), confirm_after_s_(confirm_after_s) {
  if (!dir_.empty()) std::filesystem::create_directories(dir_);
}

VirtualBoardFlash::~VirtualBoardFlash() = default;

const std::string& VirtualBoardFlash::path(int joint) { return board(joint)->flash->path(); }

VirtualBoardFlash::Board* VirtualBoardFlash::board(int joint) {
  if (dir_.empty()) return nullptr;
  const auto k = static_cast<std::size_t>(joint - 1);
  if (boards_.size() <= k) boards_.resize(k + 1);
  if (!boards_[k]) {
    auto b = std::make_unique<Board>();
    b->flash = std::make_unique<hal::sim::FileFlash>(dir_ + "/joint-" + std::to_string(joint) + ".flash", kPages);
    b->params = std::make_unique<fw::FlashParamsStorage<hal::sim::FileFlash>>(*b->flash, kParamsPage * kPageBytes);
    boards_[k] = std::move(b);
  }
  return boards_[k].get();
}

fw::ParamsStorage* VirtualBoardFlash::storage(int joint, TorqueLoopParams& params) {
  Board* b = board(joint);
  if (b == nullptr) return nullptr;
  TorqueLoopParams saved;
  const auto loaded = b->params->load(saved);
  if (loaded.found && loaded.check.ok()) {
    params = saved;
  } else if (loaded.found) {
    std::cerr << "flexctl virtual-robot: " << b->flash->path() << ": the saved set is refused ("
              << describe(loaded.check.params.status) << "): joint " << joint << " starts with the config's\n";
  }
  return b->params.get();
}

fw::BoardIdentity VirtualBoardFlash::identity(int joint) {
  fw::BoardIdentity id = robot::virtual_board_identity(joint);
  Board* b = board(joint);
  if (b == nullptr) return id;
  b->updater.emplace(*b->flash, layout_, boot::HardwareType::kVirtual, key_.data(), key_.size(), joint);
  const Updater::Boot boot = b->updater->decide_boot();
  if (boot.reverted) {
    std::cerr << "flexctl virtual-robot: joint " << joint << ": the new image never confirmed itself: back to the previous one\n";
  }
  b->bootloader = false;
  b->on_trial = b->updater->record().trial;
  b->healthy_ticks = 0;
  if (boot.start) {
    id.firmware_version = boot.info.version;
    id.build_id = boot.info.build_id;
  }
  return id;
}

bool VirtualBoardFlash::in_bootloader(int joint) const {
  const auto k = static_cast<std::size_t>(joint - 1);
  return k < boards_.size() && boards_[k] && boards_[k]->bootloader;
}

int VirtualBoardFlash::tick(ClosedLoop& loop, const protocol::CanFrame* rx, int count, protocol::CanFrame* tx, int max) {
  int sent = 0;
  const auto answer = [&](const protocol::CanFrame& f) {
    if (sent < max) tx[sent++] = f;
  };
  const auto confirm_ticks = static_cast<std::uint64_t>(confirm_after_s_ / loop.tick_s());
  for (int joint = 1; joint <= static_cast<int>(boards_.size()); ++joint) {
    Board* b = boards_[static_cast<std::size_t>(joint - 1)].get();
    if (b == nullptr || !b->updater) continue;
    if (!b->bootloader) {
      if (loop.board(joint).bootloader_requested()) {  // its answer went out this tick: the reset
        b->updater.emplace(*b->flash, layout_, boot::HardwareType::kVirtual, key_.data(), key_.size(), joint);
        b->bootloader = true;
        loop.hold_board_silent(joint, true);
      } else if (b->on_trial) {
        b->healthy_ticks = loop.board(joint).state() == protocol::JointState::kFault ? 0 : b->healthy_ticks + 1;
        if (b->healthy_ticks >= confirm_ticks && b->updater->confirm()) b->on_trial = false;
      }
      continue;
    }
    protocol::CanFrame out;
    for (int i = 0; i < count; ++i) {
      if (b->updater->receive(rx[i], out)) answer(out);
    }
    if (b->updater->step(out)) answer(out);
    if (b->updater->start_requested()) {
      loop.reset_board(joint);  // powers up through identity(): the boot decision
      loop.hold_board_silent(joint, false);
    }
  }
  return sent;
}

}  // namespace flex::closedloop
