#include <catch2/catch.hpp>
#include <cmath>
#include <iomanip>
#include <vector>

#include "fixed_printing.hpp"
#include "flex/firmware/tau_dot_estimator.hpp"
#include "sine_fit.hpp"
#include "torque_loop_reference.hpp"

using flex::fw::TauDotEstimator;
using flex::fw::TorqueQ;
using flex::fw::TorqueRateQ;

namespace {

TauDotEstimator make_estimator(double rate_hz, double cutoff_hz) {
  return TauDotEstimator(flex::fw::quantize(flex::fw::design_tau_dot(rate_hz, cutoff_hz)));
}

// Gain of the fixed-point estimator relative to an ideal differentiator at one frequency,
// measured by running it on a 10 Nm sinusoid and fitting the output's amplitude.
double measured_relative_gain(double rate_hz, double cutoff_hz, double frequency_hz) {
  constexpr double kAmplitude_Nm = 10.0;
  TauDotEstimator estimator = make_estimator(rate_hz, cutoff_hz);
  const auto ticks = static_cast<std::size_t>(0.5 * rate_hz);  // 0.5 s
  std::vector<double> tau_dot(ticks);
  for (std::size_t k = 0; k < ticks; ++k) {
    const double t_s = static_cast<double>(k) / rate_hz;
    const double tau = kAmplitude_Nm * std::sin(2.0 * M_PI * frequency_hz * t_s);
    tau_dot[k] = estimator.update(TorqueQ::from_double(tau)).to_double();
  }
  // Skip 0.1 s of transient (the pole's time constant is below 1 ms at these rates).
  const double amplitude = flex::test::fitted_amplitude(tau_dot, frequency_hz, rate_hz, ticks / 5);
  return amplitude / (kAmplitude_Nm * 2.0 * M_PI * frequency_hz);
}

// The frequency where the measured relative gain crosses 1/sqrt(2), by bisection.
double measured_minus_3dB_hz(double rate_hz, double cutoff_hz) {
  double lo = 0.5 * cutoff_hz;
  double hi = std::min(1.5 * cutoff_hz, 0.49 * rate_hz);
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (measured_relative_gain(rate_hz, cutoff_hz, mid) > M_SQRT1_2 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST_CASE("tau' estimator: -3 dB within 3 % of 300 Hz at 3 kHz and 10 kHz", "[tau_dot]") {
  for (const double rate_hz : {3000.0, 10000.0}) {
    const double f3 = measured_minus_3dB_hz(rate_hz, 300.0);
    INFO("rate " << rate_hz << " Hz: measured -3 dB at " << std::fixed << std::setprecision(4) << f3 << " Hz");
    CHECK(std::abs(f3 - 300.0) <= 0.03 * 300.0);
    // The closed-form design puts it on the cut-off up to the coefficients' quantization.
    CHECK(std::abs(f3 - 300.0) <= 0.1);
  }
}

TEST_CASE("tau' estimator: -3 dB on the cut-off over the whole rate range", "[tau_dot]") {
  for (const double rate_hz : {1000.0, 2000.0, 5000.0, 20000.0}) {
    for (const double cutoff_hz : {50.0, 300.0, 400.0}) {
      const double f3 = measured_minus_3dB_hz(rate_hz, cutoff_hz);
      INFO("rate " << rate_hz << " Hz, cut-off " << cutoff_hz << " Hz: -3 dB at " << f3);
      CHECK(std::abs(f3 - cutoff_hz) <= 0.01 * cutoff_hz);
    }
  }
}

TEST_CASE("tau' estimator: gain follows the ideal first-order response", "[tau_dot]") {
  // |H| / (A w) against 1 / sqrt(1 + (w / wc)^2), at 3 kHz, below and at the cut-off.
  for (const double f : {5.0, 60.0, 150.0, 300.0}) {
    const double ideal = 1.0 / std::sqrt(1.0 + (f / 300.0) * (f / 300.0));
    INFO("f = " << f << " Hz");
    CHECK(measured_relative_gain(3000.0, 300.0, f) == Approx(ideal).epsilon(2e-3));
  }
}

TEST_CASE("tau' estimator: a ramp gives its exact slope, the first sample gives 0", "[tau_dot]") {
  TauDotEstimator estimator = make_estimator(3000.0, 300.0);
  CHECK(estimator.update(TorqueQ::from_double(12.0)) == TorqueRateQ::zero());
  const double slope_Nm_per_s = 1500.0;  // 0.5 Nm per tick at 3 kHz
  TorqueRateQ last{};
  for (int k = 1; k <= 300; ++k) {
    last = estimator.update(TorqueQ::from_double(12.0 + slope_Nm_per_s * k / 3000.0));
  }
  CHECK(last.to_double() == Approx(slope_Nm_per_s).margin(0.01));
  estimator.reset();
  CHECK(estimator.value() == TorqueRateQ::zero());
  CHECK(estimator.update(TorqueQ::from_double(-40.0)) == TorqueRateQ::zero());
}

TEST_CASE("tau' estimator: saturates at the TorqueRateQ range on full-scale steps", "[tau_dot]") {
  TauDotEstimator estimator = make_estimator(20000.0, 300.0);
  estimator.update(TorqueQ::min());
  // A full-scale step (2048 Nm) saturates the difference at +-1024 Nm. g times that exceeds twice
  // the limit of tau', so p tau'[k-1] + g delta lies beyond it in the step's direction whatever
  // tau'[k-1] was: alternating steps must give max, min, max, ... every tick (never a wrap).
  const double gain_per_s = flex::fw::design_tau_dot(20000.0, 300.0).gain_per_s;
  REQUIRE(gain_per_s * TorqueQ::max_value() > 2.0 * TorqueRateQ::max_value());
  for (int k = 0; k < 50; ++k) {
    const bool up = k % 2 == 0;
    INFO("tick " << k);
    CHECK(estimator.update(up ? TorqueQ::max() : TorqueQ::min()) == (up ? TorqueRateQ::max() : TorqueRateQ::min()));
  }
  estimator.reset();
  estimator.update(TorqueQ::min());
  CHECK(estimator.update(TorqueQ::max()) == TorqueRateQ::max());
  CHECK(estimator.update(TorqueQ::min()) == TorqueRateQ::min());
}

TEST_CASE("tau' design: pole and gain equal the independent <cmath> design", "[tau_dot]") {
  for (const double rate_hz : {1000.0, 3000.0, 10000.0, 20000.0}) {
    for (const double cutoff_hz : {1.0, 30.0, 300.0, 440.0}) {
      const auto fixed_design = flex::fw::design_tau_dot(rate_hz, cutoff_hz);
      const auto reference = flex::test::ReferenceTauDot::design(rate_hz, cutoff_hz);
      INFO("rate " << rate_hz << ", cut-off " << cutoff_hz);
      CHECK(fixed_design.pole == Approx(reference.pole).margin(1e-9));
      CHECK(fixed_design.gain_per_s == Approx(reference.gain_per_s).epsilon(1e-8));
      CHECK(fixed_design.pole >= 0.0);
      CHECK(fixed_design.pole < 1.0);
    }
  }
}
