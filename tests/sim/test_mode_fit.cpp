// The damping-modes scenario's measurement: a second-order free response fitted to a sampled
// signal recovers its damping ratio and natural frequency, under- to over-damped, from a start
// guess off by 30 %, with quantization and a fast transient riding on it.
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>

#include "flex/scenarios/mode_fit.hpp"

namespace {

// x'' + 2 xi omega x' + omega^2 x = 0 from (x0, v0), by RK4 with 20 substeps per sample (exact
// enough, and independent of the fit's matrix exponential).
std::vector<double> free_response(double omega, double xi, double x0, double v0, double dt, int n) {
  std::vector<double> out;
  double x = x0, v = v0;
  const int sub = 20;
  const double h = dt / sub;
  auto acc = [&](double p, double q) { return -omega * omega * p - 2 * xi * omega * q; };
  for (int k = 0; k < n; ++k) {
    out.push_back(x);
    for (int s = 0; s < sub; ++s) {
      const double k1x = v, k1v = acc(x, v);
      const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
      const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
      const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("mode fit: exact free responses give their xi and omega", "[unit][scenario]") {
  const double dt = 1e-3;
  for (const double xi : {0.3, 0.7, 1.0, 1.4}) {
    for (const double omega : {8.0, 50.0, 85.0}) {
      const int n = static_cast<int>(std::ceil(6.0 / omega / dt)) + 2;
      const auto w = free_response(omega, xi, 0.004, -0.01, dt, n);
      // Start 30 % off in both, as a design would be on a robot it does not describe exactly.
      const auto fit = flex::scenarios::fit_free_response(w, 0.0, dt, 1.3 * omega, xi < 1.0 ? 0.7 * xi : 1.3 * xi);
      INFO("xi " << xi << " omega " << omega << " iterations " << fit.iterations);
      CHECK(fit.converged);
      CHECK(fit.damping_ratio == Approx(xi).epsilon(1e-4));
      CHECK(fit.natural_frequency_rad_per_s == Approx(omega).epsilon(1e-4));
      CHECK(fit.rms_residual < 1e-9);
    }
  }
}

TEST_CASE("mode fit: a rest offset, 1 urad quantization and a 1 % fast ringing move xi by < 0.02", "[unit][scenario]") {
  const double dt = 1e-3, omega = 52.0, rest = 3e-5;
  for (const double xi : {0.7, 1.0}) {
    const int n = static_cast<int>(std::ceil(6.0 / omega / dt)) + 2;
    auto w = free_response(omega, xi, 0.002, 0.0, dt, n);
    const auto ringing = free_response(250.0, 0.5, 2e-5, 0.0, dt, n);  // a joint spring's mode, 1 %
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      w[i] = std::round((w[i] + ringing[i] + rest) / 1e-6) * 1e-6;  // a 1 urad quantizer
    }
    const auto fit = flex::scenarios::fit_free_response(w, rest, dt, omega, xi);
    INFO("xi " << xi);
    CHECK(fit.converged);
    CHECK(std::abs(fit.damping_ratio - xi) < 0.02);
    CHECK(fit.natural_frequency_rad_per_s == Approx(omega).epsilon(0.02));
  }
}

TEST_CASE("mode fit: too few samples or a non-positive start is refused", "[unit][scenario]") {
  const std::vector<double> few(7, 1.0);
  CHECK_THROWS_AS(flex::scenarios::fit_free_response(few, 0.0, 1e-3, 10.0, 0.7), std::invalid_argument);
  const std::vector<double> enough(20, 1.0);
  CHECK_THROWS_AS(flex::scenarios::fit_free_response(enough, 0.0, 0.0, 10.0, 0.7), std::invalid_argument);
  CHECK_THROWS_AS(flex::scenarios::fit_free_response(enough, 0.0, 1e-3, -1.0, 0.7), std::invalid_argument);
  CHECK_THROWS_AS(flex::scenarios::fit_free_response(enough, 0.0, 1e-3, 10.0, 0.0), std::invalid_argument);
}
