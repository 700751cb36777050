// The joint-board application for the STM32G474 (joint-board-g474.elf; linked for a slot,
// joint-board-g474-slot0.elf / -slot1.elf, for the bootloader to start): the clock tree to
// 170 MHz, the board file's sensors and actuators, the configuration the flash keeps, FDCAN1 at
// 1 Mbit/s and 5 Mbit/s, the three contexts (runtime.hpp), the watchdog. Started by its
// bootloader it confirms its image after kConfirmTicks healthy ticks while the joint is not
// enabled, and a firmware update's begin sends it back to the bootloader (the handover).
// What cannot go on ends in the outputs made safe and the board kept there: a clock tree that did
// not start (no CAN without the PLL's kernel clock) or a runtime that did not configure.
#include <cstdint>

#include "flex/common/version.hpp"
#include "flex/firmware/params_storage.hpp"
#include "flex/firmware/updater.hpp"
#include "flex/hal/armv7m.hpp"
#include "flex/hal/stm32g474/flash.hpp"
#include "flex/hal/stm32g474/memory_map.hpp"
#include "flex/hal/stm32g474/mmio.hpp"
#include "flex/hal/stm32g474/rcc.hpp"
#include "flex/hal/stm32g474/startup.hpp"
#include "application.hpp"
#include "bring_up.hpp"

using namespace flex;
using namespace flex::hal::stm32g474;
using namespace flex::hal::stm32g474::app;

namespace {

constexpr std::uint32_t kConfirmTicks = 300;  // 100 ms healthy at 3 kHz
// The watchdog: past the longest page erase (24.5 ms, memory_map.hpp) with the LSI's margin.
constexpr std::uint32_t kWatchdogTimeout_us = 50'000;
// Flash waits: BSY polls (each an AHB read, >= 1/170 MHz) past t_ERASE max 24.5 ms at 170 MHz.
constexpr std::uint32_t kFlashMaxPolls = 5'000'000;
constexpr IwdgConfig kWatchdog = compute_iwdg(kWatchdogTimeout_us);
static_assert(kWatchdog.ok);
G474Flash<Mmio> g_config_flash(g_bus, kConfigAddress, kConfigBytes, kFlashMaxPolls);
G474Flash<Mmio> g_update_flash(g_bus, kUpdateAddress, kUpdateBytes, kFlashMaxPolls);
fw::FlashParamsStorage<G474Flash<Mmio>> g_storage(g_config_flash, 0);

std::uint32_t vector_table() { return g_bus.read32(hal::armv7m::scb::kVtor); }
bool started_by_bootloader() { return vector_table() == kBodyAddress[0] || vector_table() == kBodyAddress[1]; }

Handover& handover() { return *reinterpret_cast<Handover*>(kHandoverAddress); }

fw::BoardIdentity identity() {
  fw::BoardIdentity id;
  id.hardware = static_cast<std::uint32_t>(boot::HardwareType::kStm32G474);
  id.firmware_version = kProjectVersion;
  if (started_by_bootloader()) {  // the header's version (image_header.hpp: byte 12) and build id (24)
    const std::uint32_t header = vector_table() - kBodyOffset;
    if (g_bus.read32(header) == boot::kImageMagic) {
      id.firmware_version = g_bus.read32(header + 12);
      id.build_id = g_bus.read32(header + 24);
    }
  }
  for (std::uint32_t k = 0; k < 3; ++k) id.unique_id[k] = g_bus.read32(kUniqueIdAddress + 4 * k);
  return id;
}

}  // namespace

int main() {
  const ResetInfo reset = take_reset_info();
  if (!bring_up(g_bus)) stay_safe();
  G474Clocks<Mmio>(g_bus).enable(rcc::kApb1enr1, rcc::enr::kTim6);
  (void)g_board.init(100'000);  // an ADC that is not ready reads zero torque: the sensor checks stop an enabled joint
  fw::JointAppConfig c;
  c.joint = provisioned_joint(g_bus, protocol::kMaxJoints, kBoard.joint);
  c.classic = kBoard.classic_can;
  c.identity = identity();
  c.storage = &g_storage;
  (void)g_storage.load(c.params);  // the set saved, if there is a valid one (else the image's defaults stand)
  if (!fw::JointApp::create(c, g_app)) stay_safe();
  if (reset.cause == ResetCause::kWatchdog) g_app.latch_boot_fault(protocol::FaultCode::kWatchdogReset);
  if (reset.cause == ResetCause::kHardFault || reset.cause == ResetCause::kUnexpectedInterrupt) {
    g_app.latch_boot_fault(protocol::FaultCode::kHardFault);
  }
  RuntimeSettings rs;
  rs.can.timing = kFdcanTiming;
  rs.can.fd = !kBoard.classic_can;
  rs.timer_clock_hz = kSysclk_hz;  // APB1 /1
  rs.watchdog = kWatchdog;
  const RuntimeStart started = g_runtime.start(rs);
  if (started == RuntimeStart::kBadCan || started == RuntimeStart::kBadTick) stay_safe();
  bool confirmed = !started_by_bootloader();
  for (;;) {
    g_runtime.background_pass();
    if (g_app.bootloader_requested()) {  // the motor is off, the brake on: the bootloader takes the update
      board_make_safe();
      handover() = {kHandoverMagic, kStayInBootloader};
      system_reset();
    }
    if (!confirmed && g_runtime.ticks_now() >= kConfirmTicks && g_app.state() != protocol::JointState::kFault &&
        g_app.state() != protocol::JointState::kEnabled) {
      fw::Updater<G474Flash<Mmio>> updater(g_update_flash, update_layout(), boot::HardwareType::kStm32G474, nullptr, 0, g_app.joint());
      confirmed = updater.confirm();
    }
  }
}
