// The joint's sensors and actuators on the STM32G474 (hal/stm32g474/board_io.hpp) with the
// NUCLEO-G474RE board file (hal/stm32g474/board/nucleo_g474re.hpp), against a register model: the
// ADC's bring-up rules (RM0440 21.4.6-21.4.9: out of deep power-down, the regulator on before the
// calibration, enabled only after it, started only once ready), the pins' modes and alternate
// functions, the encoder's 16-bit counter extended across its wrap, the scaling of counts to the
// wire's fixed point, the PWM duty for the torque command, and the safe outputs.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include FLEX_NUCLEO_BOARD_FILE  // hal/stm32g474/board/nucleo_g474re.hpp (tests/CMakeLists.txt)
#include "flex/hal/stm32g474/memory_map.hpp"

using namespace flex;
using namespace flex::hal::stm32g474;

namespace {

struct BoardModel {
  std::map<std::uint32_t, std::uint32_t> regs{{adc::kAdc1 + adc::kCr, adc::kDeeppwd}};  // ADC_CR reset: deep power-down
  std::vector<std::string> violations;
  std::uint32_t code = 2048;  // the ADC input
  int cal_reads = 0;
  bool calibration_ends = true;  // false: ADCAL never clears (an ADC without its clock)

  std::uint32_t read32(std::uint32_t a) {
    if (a == adc::kAdc1 + adc::kCr && (regs[a] & adc::kAdcal) != 0 && calibration_ends && ++cal_reads >= 3) regs[a] &= ~adc::kAdcal;
    if (a == adc::kAdc1 + adc::kDr) regs[adc::kAdc1 + adc::kIsr] &= ~adc::kEoc;  // reading DR clears EOC
    return regs[a];
  }
  void write32(std::uint32_t a, std::uint32_t v) {
    if (a == adc::kAdc1 + adc::kIsr) {  // rc_w1
      regs[a] &= ~v;
      return;
    }
    if (a == adc::kAdc1 + adc::kCr) {
      const std::uint32_t cr = regs[a];
      if ((v & adc::kAdcal) != 0 && ((cr & adc::kDeeppwd) != 0 || (v & adc::kAdvregen) == 0 || (cr & adc::kAdvregen) == 0)) {
        violations.push_back("ADCAL without the regulator on");
      }
      if ((v & adc::kAden) != 0 && (cr & adc::kAdcal) != 0) violations.push_back("ADEN during the calibration");
      if ((v & adc::kAdstart) != 0 && (regs[adc::kAdc1 + adc::kIsr] & adc::kAdrdy) == 0) violations.push_back("ADSTART before ADRDY");
      if ((v & adc::kAden) != 0 && (cr & adc::kAden) == 0) regs[adc::kAdc1 + adc::kIsr] |= adc::kAdrdy;
      if ((v & adc::kAdstart) != 0) {
        regs[adc::kAdc1 + adc::kDr] = code;
        regs[adc::kAdc1 + adc::kIsr] |= adc::kEoc;
        v &= ~adc::kAdstart;  // a single conversion ends
      }
      regs[a] = v | (cr & adc::kAdcal);  // ADCAL: set by software, cleared by the hardware only
      if ((v & adc::kAdcal) != 0) cal_reads = 0;
      return;
    }
    if (a >= gpio::kBase && a < gpio::kBase + 3 * gpio::kPortStride && (a - gpio::kBase) % gpio::kPortStride == gpio::kBsrr) {
      std::uint32_t& odr = regs[a - gpio::kBsrr + gpio::kOdr];  // BSRR: set bits, then reset bits (9.4.7)
      odr = (odr & ~(v >> 16)) | (v & 0xFFFFu);
      return;
    }
    regs[a] = v;
  }
  std::uint32_t mode(const Pin& p) { return (regs[gpio::base(p.port) + gpio::kModer] >> 2 * p.number) & 3u; }
  std::uint32_t alternate(const Pin& p) {
    return (regs[gpio::base(p.port) + (p.number < 8 ? gpio::kAfrl : gpio::kAfrh)] >> 4 * (p.number % 8)) & 0xFu;
  }
  bool high(const Pin& p) { return (regs[gpio::base(p.port) + gpio::kOdr] >> p.number & 1u) != 0; }
};

constexpr std::uint32_t kTimerClock_hz = 170'000'000;
constexpr double kTickRate_hz = 3000.0;

}  // namespace

TEST_CASE("g474 board io: the NUCLEO-G474RE's pins, the ADC brought up by RM0440's rules, the PWM at zero torque, the outputs safe", "[g474]") {
  BoardModel m;
  G474BoardIo<BoardModel> io(m, kBoard, kTimerClock_hz, kTickRate_hz);
  REQUIRE(io.init(100));
  CHECK(m.violations.empty());
  for (const auto& v : m.violations) UNSCOPED_INFO(v);
  CHECK(m.mode(kBoard.can_rx) == 2u);
  CHECK(m.alternate(kBoard.can_rx) == 9u);  // FDCAN1 on PA11 / PA12: AF9
  CHECK(m.alternate(kBoard.can_tx) == 9u);
  CHECK(m.mode(kBoard.torque_pin) == 3u);   // analog
  CHECK(m.alternate(kBoard.encoder_a) == 2u);
  CHECK(m.alternate(kBoard.pwm_pin) == 2u);
  CHECK(m.mode(kBoard.pwm_pin) == 2u);      // the timer drives it
  CHECK(m.mode(kBoard.brake_pin) == 1u);
  CHECK_FALSE(m.high(kBoard.brake_pin));     // engaged until the application releases it
  CHECK(m.regs[tim::kTim3 + tim::kArr] == kTimerClock_hz / kBoard.pwm_hz - 1);
  CHECK(m.regs[tim::kTim3 + tim::kCcr1] == io.zero_duty());
  CHECK(m.regs[tim::kTim4 + tim::kSmcr] == tim::kSmsEncoder3);
  CHECK(m.regs[adc::kAdc1 + adc::kSqr1] == kBoard.torque_adc_channel << adc::kSq1Shift);
  // Safe again (the fault handlers' call): the PWM pin a low output, the brake engaged.
  fw::MotorOutputs run;
  run.brake = false;
  io.apply(run);
  CHECK(m.high(kBoard.brake_pin));
  io.make_safe();
  CHECK(m.mode(kBoard.pwm_pin) == 1u);
  CHECK_FALSE(m.high(kBoard.pwm_pin));
  CHECK_FALSE(m.high(kBoard.brake_pin));
  // An ADC that never becomes ready: init says so.
  BoardModel dead;
  dead.calibration_ends = false;
  G474BoardIo<BoardModel> io2(dead, kBoard, kTimerClock_hz, kTickRate_hz);
  CHECK_FALSE(io2.init(50));
}

TEST_CASE("g474 board io: counts to the wire: theta across the encoder's wrap, theta_dot over a tick, tau from the ADC, the PWM duty from u", "[g474]") {
  BoardModel m;
  G474BoardIo<BoardModel> io(m, kBoard, kTimerClock_hz, kTickRate_hz);
  REQUIRE(io.init(100));
  const double rad_per_count = 2.0 * M_PI / (kBoard.encoder_counts_per_rev * kBoard.gear_ratio);
  // Forward by 10 counts a tick from 0xFFF0 down through the wrap: 30 ticks, 300 counts.
  m.regs[tim::kTim4 + tim::kCnt] = 0xFFF0;
  (void)io.sample();  // the counter's first difference (0xFFF0 from 0)
  const double theta0 = static_cast<std::int16_t>(0xFFF0) * rad_per_count;
  fw::JointInputs in;
  for (int k = 1; k <= 30; ++k) {
    m.regs[tim::kTim4 + tim::kCnt] = (0xFFF0u + 10u * k) & 0xFFFFu;
    in = io.sample();
  }
  CHECK(in.theta.to_double() == Approx(theta0 + 300 * rad_per_count).margin(2 * protocol::ThetaWire::resolution()));
  CHECK(in.theta_dot.to_double() == Approx(10 * rad_per_count * kTickRate_hz).margin(2 * protocol::ThetaDotWire::resolution()));
  // Backward: 20 counts in one tick.
  m.regs[tim::kTim4 + tim::kCnt] = (0xFFF0u + 300u - 20u) & 0xFFFFu;
  in = io.sample();
  CHECK(in.theta_dot.to_double() == Approx(-20 * rad_per_count * kTickRate_hz).margin(2 * protocol::ThetaDotWire::resolution()));
  // At another tick rate (a parameter set's rate_hz): the same 20 counts a tick are a faster motion.
  io.set_tick_rate(6000.0);
  m.regs[tim::kTim4 + tim::kCnt] = (0xFFF0u + 300u - 40u) & 0xFFFFu;
  in = io.sample();
  CHECK(in.theta_dot.to_double() == Approx(-20 * rad_per_count * 6000.0).margin(2 * protocol::ThetaDotWire::resolution()));
  io.set_tick_rate(kTickRate_hz);
  // Torque: the conversion the last sample started, scaled from the zero code.
  m.code = 2048 + 1024;
  (void)io.sample();  // starts the conversion of the new input
  in = io.sample();
  CHECK(in.tau_Nm.to_double() == Approx(1024 * kBoard.torque_per_code_Nm).margin(1e-5));
  m.code = 0;
  (void)io.sample();
  in = io.sample();
  CHECK(in.tau_Nm.to_double() == Approx(-2048 * kBoard.torque_per_code_Nm).margin(1e-5));
  // PWM: half a period per full scale around 50 %; clamped at full scale; zero with the brake on.
  const std::uint32_t half = io.zero_duty();
  fw::MotorOutputs out;
  out.brake = false;
  out.motor_torque_Nm = fw::TorqueQ::from_double(kBoard.torque_full_scale_Nm / 2);
  io.apply(out);
  CHECK(static_cast<double>(m.regs[tim::kTim3 + tim::kCcr1]) == Approx(1.5 * half).margin(1.0));
  out.motor_torque_Nm = fw::TorqueQ::from_double(-3 * kBoard.torque_full_scale_Nm);
  io.apply(out);
  CHECK(m.regs[tim::kTim3 + tim::kCcr1] == 0u);
  out.brake = true;
  out.motor_torque_Nm = fw::TorqueQ::from_double(50.0);
  io.apply(out);
  CHECK(m.regs[tim::kTim3 + tim::kCcr1] == half);
}

TEST_CASE("g474 board io: the joint number provisioned in the key page's last word, the board file's when erased or out of range", "[g474]") {
  BoardModel m;
  m.regs[kJointNumberAddress] = 0xFFFF'FFFF;  // erased
  CHECK(provisioned_joint(m, protocol::kMaxJoints, kBoard.joint) == kBoard.joint);
  m.regs[kJointNumberAddress] = 5;
  CHECK(provisioned_joint(m, protocol::kMaxJoints, kBoard.joint) == 5);
  m.regs[kJointNumberAddress] = 0;
  CHECK(provisioned_joint(m, protocol::kMaxJoints, 2) == 2);
  m.regs[kJointNumberAddress] = 8;
  CHECK(provisioned_joint(m, protocol::kMaxJoints, 2) == 2);
  CHECK(kJointNumberAddress == kKeyAddress + 2048 - 4);  // flexctl image key-page --joint writes it there
}
