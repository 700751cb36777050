// The joint's sensors and actuators on an STM32G474 board, from a board file (a BoardConfig:
// hal/stm32g474/board/nucleo_g474re.hpp is the NUCLEO-G474RE's), over a RegisterBus (the
// registers on the board, a model in the tests):
//   torque sensor  ADC1, one software-started 12-bit conversion a tick: sample() takes the one
//                  the previous tick started and starts the next (RM0440 21.4: deep power-down
//                  left, regulator on, calibrated, enabled; 21.4.9 single conversion);
//   encoder        TIM4 in encoder mode 3 (both edges of A and B, 29.3.22), its 16-bit counter
//                  extended to 32 bits by the difference from the last tick (|moves| below 32768
//                  counts a tick); theta_dot the difference over one tick, at the tick's rate;
//   motor torque   TIM3 channel 1, PWM mode 1 (29.3.10) at pwm_hz: 50 % duty is zero, full scale
//                  at 0 and 100 %;
//   brake          a GPIO: brake_release_level releases it.
// make_safe() (the HardFault handler's first act, and every start) drives the PWM pin low as a
// plain GPIO output (no timer needed) and the brake pin to its engaged level.
// Every conversion from counts to the wire's fixed point is an integer multiply and shift whose
// factors the board file's doubles give at compile time, saturated at the type's range.
#pragma once

#include <atomic>
#include <cstdint>
#include <initializer_list>

#include "flex/common/fixed.hpp"
#include "flex/firmware/board_channels.hpp"
#include "flex/firmware/joint_control.hpp"
#include "flex/hal/stm32g474/gpio.hpp"
#include "flex/hal/stm32g474/rcc.hpp"
#include "flex/hal/stm32g474/register_bus.hpp"

namespace flex::hal::stm32g474 {

struct BoardConfig {
  std::uint32_t hse_hz = 0;  // 0: HSI16
  bool hse_bypass = false;
  int joint = 1;  // when the key page names none (memory_map.hpp: provisioned_joint)
  bool classic_can = false;  // classic CAN 2.0 frames at 1 Mbit/s instead of CAN FD at 1 / 5 Mbit/s
  Pin can_rx{}, can_tx{};
  Pin torque_pin{};
  std::uint32_t torque_adc_channel = 1;
  std::int32_t torque_zero_code = 2048;
  double torque_per_code_Nm = 0.0;
  Pin encoder_a{}, encoder_b{};
  double encoder_counts_per_rev = 4096.0;
  double gear_ratio = 1.0;
  Pin pwm_pin{};
  std::uint32_t pwm_hz = 20'000;
  double torque_full_scale_Nm = 1.0;
  Pin brake_pin{};
  bool brake_release_level = true;
};

namespace adc {  // 21.7: ADC1 and the ADC1/2 common registers
inline constexpr std::uint32_t kAdc1 = 0x5000'0000, kCommon = 0x5000'0300;
inline constexpr std::uint32_t kIsr = 0x00, kCr = 0x08, kCfgr = 0x0C, kSmpr1 = 0x14, kSqr1 = 0x30, kDr = 0x40, kCcr = 0x08;
inline constexpr std::uint32_t kAdrdy = 1u << 0, kEoc = 1u << 2, kOvr = 1u << 4;                      // ISR
inline constexpr std::uint32_t kAden = 1u << 0, kAdstart = 1u << 2, kAdvregen = 1u << 28, kDeeppwd = 1u << 29;  // CR
inline constexpr std::uint32_t kAdcaldif = 1u << 30, kAdcal = 1u << 31;
inline constexpr std::uint32_t kOvrmod = 1u << 12;        // CFGR: a conversion not read is overwritten
inline constexpr std::uint32_t kCkmodeHclkDiv4 = 3u << 16;  // CCR: synchronous, HCLK / 4 (42.5 MHz at 170)
inline constexpr std::uint32_t kSmp47_5 = 4;              // SMPR: 47.5 ADC clock cycles
inline constexpr std::uint32_t kSq1Shift = 6;
inline constexpr std::uint32_t kAhb2enrAdc12 = 1u << 13;  // RCC_AHB2ENR.ADC12EN (7.4.15)
}  // namespace adc

namespace tim {  // 29.4: TIM2 to TIM5 (general purpose)
inline constexpr std::uint32_t kTim3 = 0x4000'0400, kTim4 = 0x4000'0800;
inline constexpr std::uint32_t kCr1 = 0x00, kSmcr = 0x08, kEgr = 0x14, kCcmr1 = 0x18, kCcer = 0x20, kCnt = 0x24, kPsc = 0x28;
inline constexpr std::uint32_t kArr = 0x2C, kCcr1 = 0x34;
inline constexpr std::uint32_t kCen = 1u << 0, kArpe = 1u << 7, kUg = 1u << 0;
inline constexpr std::uint32_t kSmsEncoder3 = 3;                // SMCR.SMS = 0011: both inputs' edges
inline constexpr std::uint32_t kCc1sTi1 = 1u << 0, kCc2sTi2 = 1u << 8;  // CCMR1: CC1 and CC2 as inputs from TI1, TI2
inline constexpr std::uint32_t kOc1pe = 1u << 3, kOc1mPwm1 = 6u << 4;   // CCMR1: preload, PWM mode 1 (0110)
inline constexpr std::uint32_t kCc1e = 1u << 0;
inline constexpr std::uint32_t kApb1enr1Tim3 = 1u << 1, kApb1enr1Tim4 = 1u << 2;  // RCC_APB1ENR1 (7.4.17)
}  // namespace tim

// The wire's fixed point per count, Q32 (integer at compile time): theta raw = counts x kTheta >> 32.
// theta_dot's is per count a tick, so it depends on the tick's rate (theta_dot_per_count_q32()).
struct BoardScaling {
  std::int64_t theta_per_count_q32 = 0, theta_dot_per_count_q32 = 0, torque_per_code_q32 = 0;
  std::int64_t max_counts = 0;  // |counts| beyond which theta saturates (the product stays in 64 bits)
  std::uint32_t pwm_arr = 0;    // the PWM's period in timer counts - 1
  std::int64_t pwm_per_Nm_q32 = 0;  // half a period per full scale, per TorqueQ raw unit
};

inline constexpr double kTwoPi = 6.283185307179586;
inline constexpr double kQ32 = 4294967296.0;

constexpr std::int64_t theta_dot_per_count_q32(const BoardConfig& b, double tick_rate_hz) {
  const double rad_per_count = kTwoPi / (b.encoder_counts_per_rev * b.gear_ratio);
  return static_cast<std::int64_t>(rad_per_count * tick_rate_hz * fx::detail::pow2(protocol::kThetaDotFrac) * kQ32 + 0.5);
}

constexpr BoardScaling board_scaling(const BoardConfig& b, std::uint32_t timer_clock_hz, double tick_rate_hz) {
  BoardScaling s;
  const double rad_per_count = kTwoPi / (b.encoder_counts_per_rev * b.gear_ratio);
  s.theta_per_count_q32 = static_cast<std::int64_t>(rad_per_count * fx::detail::pow2(protocol::kThetaFrac) * kQ32 + 0.5);
  s.theta_dot_per_count_q32 = theta_dot_per_count_q32(b, tick_rate_hz);
  s.torque_per_code_q32 = static_cast<std::int64_t>(b.torque_per_code_Nm * fx::detail::pow2(fw::TorqueQ::kFracBits) * kQ32 + 0.5);
  s.max_counts = (std::int64_t{1} << 62) / s.theta_per_count_q32;
  s.pwm_arr = timer_clock_hz / b.pwm_hz - 1;
  s.pwm_per_Nm_q32 = static_cast<std::int64_t>((s.pwm_arr + 1) / 2.0 / b.torque_full_scale_Nm / fx::detail::pow2(fw::TorqueQ::kFracBits) * kQ32);
  return s;
}

// The motor's PWM pin a plain output, low; the brake engaged. Registers only (no state, no timer):
// the fault handlers' and the bootloader's.
template <RegisterBus Bus>
void make_outputs_safe(Bus& bus, const BoardConfig& c) {
  set_pin(bus, c.brake_pin, !c.brake_release_level);
  configure_pin(bus, {c.brake_pin.port, c.brake_pin.number, PinMode::kOutput, 0});
  set_pin(bus, c.pwm_pin, false);
  configure_pin(bus, {c.pwm_pin.port, c.pwm_pin.number, PinMode::kOutput, 0});
}

template <RegisterBus Bus>
class G474BoardIo {
 public:
  // tick_rate_hz: the tick's until set_tick_rate (the parameter set's rate_hz).
  constexpr G474BoardIo(Bus& bus, const BoardConfig& config, std::uint32_t timer_clock_hz, double tick_rate_hz)
      : bus_(bus), c_(config), s_(board_scaling(config, timer_clock_hz, tick_rate_hz)),
        theta_dot_q32_{s_.theta_dot_per_count_q32, s_.theta_dot_per_count_q32} {}

  // Clocks, pins and peripherals; the outputs safe. False: the ADC did not become ready within
  // max_polls reads (the torque sensor then reads its zero code: the supervisor's sensor checks
  // stop an enabled joint).
  bool init(std::uint32_t max_polls) {
    G474Clocks<Bus> clocks(bus_);
    clocks.enable(rcc::kAhb2enr, rcc::enr::kGpioa | rcc::enr::kGpiob | rcc::enr::kGpioc | adc::kAhb2enrAdc12);
    clocks.enable(rcc::kApb1enr1, tim::kApb1enr1Tim3 | tim::kApb1enr1Tim4);
    make_safe();
    for (const Pin& p : {c_.can_rx, c_.can_tx, c_.torque_pin, c_.encoder_a, c_.encoder_b}) configure_pin(bus_, p);
    // Encoder: TI1 and TI2 as inputs, both edges counted, the full 16-bit range.
    bus_.write32(tim::kTim4 + tim::kCcmr1, tim::kCc1sTi1 | tim::kCc2sTi2);
    bus_.write32(tim::kTim4 + tim::kSmcr, tim::kSmsEncoder3);
    bus_.write32(tim::kTim4 + tim::kArr, 0xFFFF);
    bus_.write32(tim::kTim4 + tim::kCr1, tim::kCen);
    last_count_ = static_cast<std::uint16_t>(bus_.read32(tim::kTim4 + tim::kCnt));
    // PWM: the period, zero torque, preloaded compare, then the pin to the timer.
    bus_.write32(tim::kTim3 + tim::kPsc, 0);
    bus_.write32(tim::kTim3 + tim::kArr, s_.pwm_arr);
    bus_.write32(tim::kTim3 + tim::kCcr1, zero_duty());
    bus_.write32(tim::kTim3 + tim::kCcmr1, tim::kOc1mPwm1 | tim::kOc1pe);
    bus_.write32(tim::kTim3 + tim::kCcer, tim::kCc1e);
    bus_.write32(tim::kTim3 + tim::kEgr, tim::kUg);
    bus_.write32(tim::kTim3 + tim::kCr1, tim::kArpe | tim::kCen);
    configure_pin(bus_, c_.pwm_pin);
    return start_adc(max_polls);
  }

  // The control interrupt's sample: the conversion the last tick started, the next started.
  fw::JointInputs sample() {
    fw::JointInputs in;
    const std::uint16_t count = static_cast<std::uint16_t>(bus_.read32(tim::kTim4 + tim::kCnt));
    const auto step = static_cast<std::int16_t>(static_cast<std::uint16_t>(count - last_count_));
    last_count_ = count;
    counts_ = clamp(counts_ + step, s_.max_counts);
    in.theta = protocol::ThetaWire::from_raw(fx::detail::saturate_to_int32((counts_ * s_.theta_per_count_q32) >> 32));
    const std::int64_t per_count = theta_dot_q32_[active_];
    in.theta_dot = protocol::ThetaDotWire::from_raw(fx::detail::saturate_to_int32((std::int64_t{step} * per_count) >> 32));
    if ((bus_.read32(adc::kAdc1 + adc::kIsr) & adc::kEoc) != 0) code_ = static_cast<std::int32_t>(bus_.read32(adc::kAdc1 + adc::kDr) & 0xFFFu);
    bus_.write32(adc::kAdc1 + adc::kCr, adc::kAdvregen | adc::kAden | adc::kAdstart);
    in.tau_Nm = fw::TorqueQ::from_raw(fx::detail::saturate_to_int32((std::int64_t{code_ - c_.torque_zero_code} * s_.torque_per_code_q32) >> 32));
    return in;
  }

  void apply(const fw::MotorOutputs& out) {
    const std::int64_t half = (s_.pwm_arr + 1) / 2;
    const std::int64_t offset = out.brake ? 0 : clamp((std::int64_t{out.motor_torque_Nm.raw()} * s_.pwm_per_Nm_q32) >> 32, half);
    bus_.write32(tim::kTim3 + tim::kCcr1, static_cast<std::uint32_t>(half + offset));
    set_pin(bus_, c_.brake_pin, out.brake ? !c_.brake_release_level : c_.brake_release_level);
  }

  void make_safe() { make_outputs_safe(bus_, c_); }

  // The background, for a new tick rate: theta_dot's factor into the slot the control interrupt
  // does not read, then the one-word index flipped (no torn 64-bit read in the interrupt).
  void set_tick_rate(double tick_rate_hz) {
    const int next = 1 - active_;
    theta_dot_q32_[next] = theta_dot_per_count_q32(c_, tick_rate_hz);
    std::atomic_signal_fence(std::memory_order_release);
    active_ = next;
  }
  std::int64_t theta_dot_per_count() const { return theta_dot_q32_[active_]; }

  std::uint32_t zero_duty() const { return (s_.pwm_arr + 1) / 2; }
  const BoardScaling& scaling() const { return s_; }

 private:
  static std::int64_t clamp(std::int64_t v, std::int64_t limit) { return v > limit ? limit : (v < -limit ? -limit : v); }

  bool start_adc(std::uint32_t max_polls) {
    const std::uint32_t a = adc::kAdc1;
    bus_.write32(adc::kCommon + adc::kCcr, adc::kCkmodeHclkDiv4);
    bus_.write32(a + adc::kCr, 0);  // DEEPPWD cleared
    bus_.write32(a + adc::kCr, adc::kAdvregen);
    // t_ADCVREG_STUP (20 us, the datasheet's): max_polls reads of ISR outlast it.
    for (std::uint32_t k = 0; k < max_polls; ++k) (void)bus_.read32(a + adc::kIsr);
    bus_.write32(a + adc::kCr, adc::kAdvregen | adc::kAdcal);  // single-ended calibration (ADCALDIF 0)
    if (!wait(a + adc::kCr, adc::kAdcal, 0, max_polls)) return false;
    // 21.4.8: four ADC clocks (16 HCLK at /4) from the calibration's end to ADEN: reads of ISR.
    for (int k = 0; k < 16; ++k) (void)bus_.read32(a + adc::kIsr);
    const std::uint32_t ch = c_.torque_adc_channel;
    const std::uint32_t smpr = ch < 10 ? adc::kSmpr1 : adc::kSmpr1 + 4;
    bus_.write32(a + smpr, adc::kSmp47_5 << 3 * (ch % 10));
    bus_.write32(a + adc::kSqr1, ch << adc::kSq1Shift);  // L = 0: one conversion
    bus_.write32(a + adc::kCfgr, adc::kOvrmod);
    bus_.write32(a + adc::kIsr, adc::kAdrdy);
    bus_.write32(a + adc::kCr, adc::kAdvregen | adc::kAden);
    if (!wait(a + adc::kIsr, adc::kAdrdy, adc::kAdrdy, max_polls)) return false;
    bus_.write32(a + adc::kCr, adc::kAdvregen | adc::kAden | adc::kAdstart);
    return true;
  }
  bool wait(std::uint32_t address, std::uint32_t mask, std::uint32_t value, std::uint32_t polls) {
    for (std::uint32_t k = 0; k < polls; ++k) {
      if ((bus_.read32(address) & mask) == value) return true;
    }
    return false;
  }

  Bus& bus_;
  BoardConfig c_;
  BoardScaling s_;
  std::int64_t theta_dot_q32_[2];
  volatile int active_ = 0;  // written by the background only
  std::uint16_t last_count_ = 0;
  std::int64_t counts_ = 0;
  std::int32_t code_ = 0;
};

}  // namespace flex::hal::stm32g474
