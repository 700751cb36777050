#include "flex/boards/sim_update_bus.hpp"

namespace flex::boards {

fw::SlotLayout sim_slot_layout(std::uint32_t slot_kib, std::uint32_t& flash_pages) {
  constexpr std::uint32_t kPage = hal::sim::SimFlash::kG474PageBytes;
  fw::SlotLayout l;
  // The body at 256 and the header before it: a slot holds slot_kib KiB of image and its alignment.
  const std::uint32_t pages = (slot_kib * 1024 + l.body_offset + kPage - 1) / kPage;
  l.slot_bytes = pages * kPage;
  l.slot_offset[0] = 0;
  l.slot_offset[1] = l.slot_bytes;
  l.boot_record_offset = 2 * l.slot_bytes;
  flash_pages = 2 * pages + 2;
  return l;
}

SimUpdateBus::Board::Board(const SimUpdateOptions& o, int joint)
    : flash(o.flash_pages) {
  updater.emplace(flash, o.layout, o.hardware, o.key.data(), o.key.size(), joint);
}

SimUpdateBus::SimUpdateBus(SimUpdateOptions options) : options_(std::move(options)), bus_(options_.bus, options_.boards + 1) {
  for (int j = 1; j <= options_.boards; ++j) boards_.push_back(std::make_unique<Board>(options_, j));
}

SimUpdateBus::Updater::Boot SimUpdateBus::reboot(int joint) {
  Board& b = *boards_.at(static_cast<std::size_t>(joint - 1));
  b.updater.emplace(b.flash, options_.layout, options_.hardware, options_.key.data(), options_.key.size(), joint);
  b.free_at_s = t_s_;
  return b.updater->decide_boot();
}

bool SimUpdateBus::send(const protocol::CanFrame& frame) { return bus_.send(0, frame, t_s_); }

void SimUpdateBus::run_boards() {
  bus_.run_until(t_s_);
  for (std::size_t k = 0; k < boards_.size(); ++k) {
    Board& b = *boards_[k];
    const int station = static_cast<int>(k) + 1;
    while (b.free_at_s <= t_s_) {
      const double busy_before = b.flash.busy_s();
      protocol::CanFrame in, out;
      bool answered = false;
      if (b.updater->phase() == protocol::BootPhase::kErasing) {
        answered = b.updater->step(out);
      } else if (bus_.receive(station, t_s_, &in, 1) == 1) {
        answered = b.updater->receive(in, out);
      } else {
        break;  // nothing to do
      }
      b.free_at_s = std::max(b.free_at_s, t_s_) + (b.flash.busy_s() - busy_before);
      if (answered) bus_.send(station, out, b.free_at_s);
    }
  }
}

int SimUpdateBus::receive(protocol::CanFrame* out, int max, double timeout_s) {
  const double until = t_s_ + timeout_s;
  for (;;) {
    run_boards();
    const int n = bus_.receive(0, t_s_, out, max);
    if (n > 0 || t_s_ >= until) return n;
    t_s_ = std::min(until, t_s_ + options_.step_s);
  }
}

}  // namespace flex::boards
