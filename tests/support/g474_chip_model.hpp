// The parts of an STM32G474 the joint board's runtime touches, as one RegisterBus for the tests
// (hal/stm32g474/runtime.hpp): FDCAN1 (g474_fdcan_model.hpp), the IWDG (g474_iwdg_model.hpp),
// TIM6 (RM0440 32.3: an update every ARR + 1 counts sets UIF, rc_w0; 32.4), the NVIC's enable,
// pending and priority registers (ARMv7-M B3.4), and every other address a plain register. The
// test's processor: service() runs the pending interrupts as the NVIC would, the highest priority
// first (the lowest number), each to its end (the tests call it between background passes).
#pragma once

#include <cstdint>
#include <functional>
#include <map>

#include "flex/hal/armv7m.hpp"
#include "flex/hal/stm32g474/interrupts.hpp"
#include "flex/hal/stm32g474/tick_timer.hpp"
#include "g474_fdcan_model.hpp"
#include "g474_iwdg_model.hpp"

namespace flex::test {

struct Tim6Model {
  std::uint32_t cr1 = 0, dier = 0, sr = 0, psc = 0, arr = 0xFFFF;
  std::uint32_t read32(std::uint32_t offset) const {
    namespace t = hal::stm32g474::tim6;
    return offset == t::kCr1 ? cr1 : offset == t::kDier ? dier : offset == t::kSr ? sr : offset == t::kPsc ? psc : offset == t::kArr ? arr : 0;
  }
  void write32(std::uint32_t offset, std::uint32_t v) {
    namespace t = hal::stm32g474::tim6;
    if (offset == t::kCr1) cr1 = v;
    if (offset == t::kDier) dier = v;
    if (offset == t::kSr) sr &= v;  // rc_w0
    if (offset == t::kPsc) psc = v;
    if (offset == t::kArr) arr = v;
    if (offset == t::kEgr && (v & t::kUg) != 0 && (cr1 & t::kUrs) == 0) sr |= t::kUif;  // URS: no flag for UG
  }
  void update() {  // one period elapsed
    if ((cr1 & hal::stm32g474::tim6::kCen) != 0) sr |= hal::stm32g474::tim6::kUif;
  }
};

class G474ChipModel {
 public:
  G474FdcanModel can;
  IwdgModel watchdog;
  Tim6Model tim6;

  std::uint32_t read32(std::uint32_t a) {
    namespace s = hal::stm32g474;
    if (fdcan_address(a)) return can.read32(a);
    if (a >= s::iwdg::kBase && a < s::iwdg::kBase + 0x400) return watchdog.read32(a);
    if (a >= s::tim6::kBase && a < s::tim6::kBase + 0x400) return tim6.read32(a - s::tim6::kBase);
    const auto it = registers_.find(a);
    return it == registers_.end() ? 0u : it->second;
  }
  void write32(std::uint32_t a, std::uint32_t v) {
    namespace s = hal::stm32g474;
    namespace nvic = hal::armv7m::nvic;
    if (fdcan_address(a)) return can.write32(a, v);
    if (a >= s::iwdg::kBase && a < s::iwdg::kBase + 0x400) return watchdog.write32(a, v);
    if (a >= s::tim6::kBase && a < s::tim6::kBase + 0x400) return tim6.write32(a - s::tim6::kBase, v);
    if (a >= nvic::kIser0 && a < nvic::kIser0 + 16) {  // set-enable: 1s set, 0s leave
      registers_[a] |= v;
    } else if (a >= nvic::kIspr0 && a < nvic::kIspr0 + 16) {
      registers_[a] |= v;
    } else {
      registers_[a] = v;
    }
  }

  bool enabled(int irq) { return (read32(hal::armv7m::nvic::word(hal::armv7m::nvic::kIser0, irq)) & hal::armv7m::nvic::bit(irq)) != 0; }
  std::uint8_t priority(int irq) { return static_cast<std::uint8_t>(read32(hal::armv7m::nvic::kIpr + (irq & ~3)) >> 8 * (irq & 3)); }

  // The interrupts that are pending and enabled run, by priority, until none is; the handlers as
  // the image's vector table has them. Returns how many ran.
  int service(const std::function<void()>& tick, const std::function<void()>& receive, const std::function<void()>& error) {
    namespace irq = hal::stm32g474::irq;
    int ran = 0;
    for (int guard = 0; guard < 1000; ++guard) {
      int best = -1;
      for (const int n : {irq::kTim6Dacunder, irq::kFdcan1It0, irq::kFdcan1It1}) {
        if (!enabled(n) || !pending(n)) continue;
        if (best < 0 || priority(n) < priority(best)) best = n;
      }
      if (best < 0) return ran;
      clear_soft_pending(best);
      (best == irq::kTim6Dacunder ? tick : best == irq::kFdcan1It0 ? receive : error)();
      ++ran;
    }
    return ran;  // an interrupt that never stops pending: the test sees 1000
  }

 private:
  static bool fdcan_address(std::uint32_t a) {
    namespace f = hal::stm32g474::fdcan;
    return (a >= f::kFdcan1Base && a < f::kFdcan1Base + 0x400) || (a >= f::kMessageRamBase && a < f::kMessageRamBase + f::kMessageRamBytes);
  }
  bool pending(int n) {
    namespace irq = hal::stm32g474::irq;
    namespace t = hal::stm32g474::tim6;
    const bool soft = (read32(hal::armv7m::nvic::word(hal::armv7m::nvic::kIspr0, n)) & hal::armv7m::nvic::bit(n)) != 0;
    if (n == irq::kTim6Dacunder) return soft || ((tim6.sr & t::kUif) != 0 && (tim6.dier & t::kUie) != 0);
    return soft || can.line_pending(n == irq::kFdcan1It0 ? 0 : 1);
  }
  void clear_soft_pending(int n) { registers_[hal::armv7m::nvic::word(hal::armv7m::nvic::kIspr0, n)] &= ~hal::armv7m::nvic::bit(n); }

  std::map<std::uint32_t, std::uint32_t> registers_;
};

}  // namespace flex::test
