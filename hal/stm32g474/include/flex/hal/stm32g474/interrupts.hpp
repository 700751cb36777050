// The STM32G474's interrupt positions the joint board uses (RM0440 14.3 Table 100; 102 in all,
// 14.1) and their priorities: control above CAN above the background (thread mode). The NVIC
// implements the top 4 bits of each priority byte (14.1: 16 levels).
#pragma once

#include <cstdint>

namespace flex::hal::stm32g474::irq {

inline constexpr int kCount = 102;
inline constexpr int kFdcan1It0 = 21;  // FDCAN1 interrupt line 0: the receive group
inline constexpr int kFdcan1It1 = 22;  // FDCAN1 interrupt line 1: the error states
inline constexpr int kTim6Dacunder = 54;  // TIM6's update (shared with the DAC1/3 underrun, which stays off)

inline constexpr std::uint8_t kControlPriority = 0x00, kCanPriority = 0x10;

}  // namespace flex::hal::stm32g474::irq
