#include "flex/scenarios/mode_fit.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace flex::scenarios {

namespace {

// The residual norm^2 of the best (w0, v0, c) for this (omega, xi).
double residual2(const std::vector<double>& w, double rest, double dt, double omega, double xi) {
  Eigen::Matrix2d F;
  F << 0.0, 1.0, -omega * omega, -2.0 * xi * omega;
  const Eigen::Matrix2d Phi = (F * dt).exp();
  const auto n = static_cast<Eigen::Index>(w.size());
  Eigen::MatrixXd A(n, 2);
  Eigen::RowVector2d row(1.0, 0.0);  // [1 0] Phi^k
  for (Eigen::Index k = 0; k < n; ++k) {
    A(k, 0) = row(0);
    A(k, 1) = row(1);
    row = row * Phi;
  }
  const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(w.data(), n).array() - rest;
  const Eigen::Vector2d x = A.colPivHouseholderQr().solve(y);
  return (A * x - y).squaredNorm();
}

}  // namespace

ModeFit fit_free_response(const std::vector<double>& w, double rest, double dt_s, double initial_omega_rad_per_s,
                          double initial_damping_ratio) {
  if (w.size() < 8 || !(dt_s > 0.0) || !(initial_omega_rad_per_s > 0.0) || !(initial_damping_ratio > 0.0)) {
    throw std::invalid_argument("mode fit: needs >= 8 samples, dt > 0 and a positive initial omega and xi");
  }
  // Parameters p = (log omega, log xi): both stay positive, and the steps are relative.
  Eigen::Vector2d p(std::log(initial_omega_rad_per_s), std::log(initial_damping_ratio));
  auto cost = [&](const Eigen::Vector2d& q) { return residual2(w, rest, dt_s, std::exp(q(0)), std::exp(q(1))); };
  double f = cost(p), lambda = 1e-3;
  ModeFit out;
  constexpr int kMaxIterations = 100;
  constexpr double kStep = 1e-6;  // finite-difference step in log units
  for (out.iterations = 0; out.iterations < kMaxIterations; ++out.iterations) {
    // Gradient and Hessian of the cost by central differences (two parameters: cheap and robust).
    Eigen::Vector2d g;
    Eigen::Matrix2d H;
    for (int i = 0; i < 2; ++i) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e(i) = kStep;
      const double fp = cost(p + e), fm = cost(p - e);
      g(i) = (fp - fm) / (2 * kStep);
      H(i, i) = (fp - 2 * f + fm) / (kStep * kStep);
    }
    {
      const Eigen::Vector2d a(kStep, kStep), b(kStep, -kStep);
      H(0, 1) = H(1, 0) = (cost(p + a) - cost(p + b) - cost(p - b) + cost(p - a)) / (4 * kStep * kStep);
    }
    bool stepped = false;
    while (lambda < 1e12) {
      Eigen::Matrix2d Hd = H;
      Hd.diagonal() += lambda * (H.diagonal().cwiseAbs() + Eigen::Vector2d::Constant(1e-12 + 1e-9 * f));
      const Eigen::Vector2d step = -Hd.ldlt().solve(g);
      const Eigen::Vector2d next = p + step;
      const double fn = cost(next);
      if (std::isfinite(fn) && fn < f) {
        const bool small = step.cwiseAbs().maxCoeff() < 1e-9;
        p = next;
        f = fn;
        lambda = std::max(lambda / 10.0, 1e-9);
        stepped = true;
        if (small) out.converged = true;
        break;
      }
      lambda *= 10.0;
    }
    if (!stepped) {
      out.converged = true;  // no descent left: a minimum to the finite differences' precision
      break;
    }
    if (out.converged) break;
  }
  out.natural_frequency_rad_per_s = std::exp(p(0));
  out.damping_ratio = std::exp(p(1));
  out.rms_residual = std::sqrt(f / static_cast<double>(w.size()));
  return out;
}

}  // namespace flex::scenarios
