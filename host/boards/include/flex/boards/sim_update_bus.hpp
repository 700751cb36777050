// Boards in their bootloaders on the simulated bus, in simulated time: each an Updater
// (firmware/updater.hpp) on the STM32G4 flash model, station j of a SimBus (the node is station
// 0), busy for each flash operation's time (the model's program and erase times) and taking the
// frames that wait in its receive queue (the bus model's, 32 deep: a board that falls behind
// loses frames there, as a full receive ring would) when it is free again. A BoardLink for the
// flasher: the update's bus time and flash time are those of the models, which is what the
// flashing time table reports.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "flex/boards/board_link.hpp"
#include "flex/firmware/updater.hpp"
#include "flex/hal/sim/sim_bus.hpp"
#include "flex/hal/sim/sim_flash.hpp"

namespace flex::boards {

struct SimUpdateOptions {
  hal::sim::SimBusConfig bus{};
  int boards = 7;  // joints 1 ... boards
  fw::SlotLayout layout{};
  std::uint32_t flash_pages = 0;
  boot::HardwareType hardware = boot::HardwareType::kStm32G474;
  std::vector<std::uint8_t> key;
  double step_s = 10e-6;  // the simulation's time step
};

// A layout for images of up to slot_kib KiB: two slots, the boot record's two pages after them.
fw::SlotLayout sim_slot_layout(std::uint32_t slot_kib, std::uint32_t& flash_pages);

class SimUpdateBus final : public BoardLink {
 public:
  explicit SimUpdateBus(SimUpdateOptions options);

  bool send(const protocol::CanFrame& frame) override;
  int receive(protocol::CanFrame* out, int max, double timeout_s) override;
  double now_s() override { return t_s_; }

  using Updater = fw::Updater<hal::sim::SimFlash>;
  Updater& board(int joint) { return *boards_.at(static_cast<std::size_t>(joint - 1))->updater; }
  hal::sim::SimFlash& flash(int joint) { return boards_.at(static_cast<std::size_t>(joint - 1))->flash; }
  // A reset of the board: its bootloader starts again on the same flash (what the flash holds stays).
  Updater::Boot reboot(int joint);
  const hal::sim::SimBus& bus() const { return bus_; }
  hal::sim::SimBus& bus() { return bus_; }  // fault injection

 private:
  struct Board {
    Board(const SimUpdateOptions& o, int joint);
    hal::sim::SimFlash flash;
    std::optional<Updater> updater;  // a reboot constructs it anew
    double free_at_s = 0.0;
  };
  void run_boards();  // every board that is free takes its next frame or erase step, at t_s_

  SimUpdateOptions options_;
  hal::sim::SimBus bus_;
  std::vector<std::unique_ptr<Board>> boards_;
  double t_s_ = 0.0;
};

}  // namespace flex::boards
