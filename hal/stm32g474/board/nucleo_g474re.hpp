// The board file: where the joint's sensors and actuators are on this board, and their scaling.
// Edit a copy of this file for your hardware and point the g474 build at it
// (cmake --preset g474 -DFLEX_G474_BOARD_FILE=/path/to/your_board.hpp); the fields are
// board_io.hpp's BoardConfig, each with its unit. The default is a bare NUCLEO-G474RE (UM2505),
// so that the image runs on it with nothing attached:
//   torque sensor  ADC1 channel 1 on PA0 (Arduino A0): a bridge amplifier's 0-3.3 V, zero at mid-scale
//   encoder        TIM4 in encoder mode on PB6 / PB7 (A and B, AF2; PB6 is Arduino D10)
//   motor torque   TIM3 channel 1 PWM on PA6 (Arduino D12, AF2): 50 % duty is zero torque
//   brake          PA5 (Arduino D13, the green user LED LD2): high releases, low engages; the
//                  LED lit means the brake is released
//   CAN            FDCAN1 on PA11 (RX) / PA12 (TX), AF9, to a CAN FD transceiver (Morpho CN10)
//   clock          HSI16 (the Nucleo's 24 MHz crystal X3 works too: hse_hz = 24'000'000)
// Pins and alternate functions are DS12288's (the datasheet's alternate function table), as
// rm0440_io_notes.md records them with their sources.
#pragma once

#include "flex/hal/stm32g474/board_io.hpp"

namespace flex::hal::stm32g474 {

inline constexpr BoardConfig kBoard{
    .hse_hz = 0,
    .hse_bypass = false,
    .joint = 1,  // unless the key page names the joint (flexctl image key-page --joint N)
    .classic_can = false,
    .can_rx = {Port::kA, 11, PinMode::kAlternate, 9},
    .can_tx = {Port::kA, 12, PinMode::kAlternate, 9},
    .torque_pin = {Port::kA, 0, PinMode::kAnalog, 0},
    .torque_adc_channel = 1,
    .torque_zero_code = 2048,
    .torque_per_code_Nm = 176.0 / 2048.0,  // +-176 Nm over the half ranges (the default robot's rating)
    .encoder_a = {Port::kB, 6, PinMode::kAlternate, 2},
    .encoder_b = {Port::kB, 7, PinMode::kAlternate, 2},
    .encoder_counts_per_rev = 4096.0,  // 1024 lines, 4 counts per line
    .gear_ratio = 100.0,
    .pwm_pin = {Port::kA, 6, PinMode::kAlternate, 2},
    .pwm_hz = 20'000,
    .torque_full_scale_Nm = 176.0,
    .brake_pin = {Port::kA, 5, PinMode::kOutput, 0},
    .brake_release_level = true,
};

}  // namespace flex::hal::stm32g474
