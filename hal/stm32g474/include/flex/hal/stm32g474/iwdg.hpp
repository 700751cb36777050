// The STM32G474's independent watchdog (RM0440 section 35), the joint board's last line when its
// background stops: configured once (35.3.2: start, unlock, prescaler, reload, wait for the
// update, refresh) and fed by the same rule as the QEMU image's watchdog (only when the control
// interrupt has run since the last feed, runtime.cpp), so a stopped tick ends in a reset too. On
// expiry it resets the chip (35.3.1; RCC_CSR.IWDGRSTF tells the next boot). It runs on the LSI,
// 32 kHz nominal (RM0440 7.2.6; its tolerance is the datasheet's: the timeout is chosen on the
// nominal clock, and the board file keeps a margin for it).
#pragma once

#include <cstdint>

#include "flex/hal/stm32g474/register_bus.hpp"

namespace flex::hal::stm32g474 {

namespace iwdg {
inline constexpr std::uint32_t kBase = 0x4000'3000;                       // RM0440 2.2.2 Table 3
inline constexpr std::uint32_t kKr = 0x00, kPr = 0x04, kRlr = 0x08, kSr = 0x0C;  // 35.4.1-35.4.4
inline constexpr std::uint32_t kStart = 0xCCCC, kUnlock = 0x5555, kReload = 0xAAAA;
inline constexpr std::uint32_t kLsi_hz = 32'000;
inline constexpr std::uint32_t kReloadMax = 0xFFF;  // RL[11:0]
}  // namespace iwdg

// PR (the prescaler /4 x 2^PR, codes 0 to 6) and RL (counts - 1) for a timeout, the finest
// prescaler that reaches it, rounded up to whole counts (never shorter than asked); ok false if
// even /256 x 4096 counts is too short, or the timeout is 0.
struct IwdgConfig {
  bool ok = false;
  std::uint32_t pr = 0, rl = 0;
  constexpr std::uint64_t timeout_us(std::uint32_t lsi_hz = iwdg::kLsi_hz) const {
    return (std::uint64_t{4} << pr) * (rl + 1) * 1'000'000 / lsi_hz;
  }
};
constexpr IwdgConfig compute_iwdg(std::uint32_t timeout_us, std::uint32_t lsi_hz = iwdg::kLsi_hz) {
  if (timeout_us == 0 || lsi_hz == 0) return {};
  for (std::uint32_t pr = 0; pr <= 6; ++pr) {
    const std::uint64_t per_count_us_num = (std::uint64_t{4} << pr) * 1'000'000;  // one count: this / lsi_hz us
    const std::uint64_t counts = (std::uint64_t{timeout_us} * lsi_hz + per_count_us_num - 1) / per_count_us_num;
    if (counts >= 1 && counts - 1 <= iwdg::kReloadMax) return {true, pr, static_cast<std::uint32_t>(counts - 1)};
  }
  return {};
}

template <RegisterBus Bus>
class G474Watchdog {
 public:
  explicit constexpr G474Watchdog(Bus& bus) : bus_(bus) {}

  // Started (it cannot be stopped again but by a reset), configured, refreshed. False: the
  // update of PR or RL did not end within max_polls reads of SR (the watchdog runs regardless).
  bool start(const IwdgConfig& c, std::uint32_t max_polls) {
    bus_.write32(iwdg::kBase + iwdg::kKr, iwdg::kStart);
    bus_.write32(iwdg::kBase + iwdg::kKr, iwdg::kUnlock);
    bus_.write32(iwdg::kBase + iwdg::kPr, c.pr);
    bus_.write32(iwdg::kBase + iwdg::kRlr, c.rl);
    bool updated = false;
    for (std::uint32_t k = 0; k < max_polls && !updated; ++k) updated = bus_.read32(iwdg::kBase + iwdg::kSr) == 0;
    bus_.write32(iwdg::kBase + iwdg::kKr, iwdg::kReload);  // also locks PR and RL again
    return updated;
  }

  // The feed rule: a refresh only if the control interrupt's tick count moved since the last one.
  void feed(std::uint32_t control_ticks) {
    if (control_ticks == fed_at_ && fed_once_) return;
    fed_at_ = control_ticks;
    fed_once_ = true;
    bus_.write32(iwdg::kBase + iwdg::kKr, iwdg::kReload);
  }

 private:
  Bus& bus_;
  std::uint32_t fed_at_ = 0;
  bool fed_once_ = false;
};

}  // namespace flex::hal::stm32g474
