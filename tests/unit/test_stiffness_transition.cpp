// control::StiffnessTransition: the rate limit, the energy tank paying for a stiffening, a
// softening refilling it, bad options refused.
#include <catch2/catch.hpp>
#include <stdexcept>

#include "flex/control/stiffness_transition.hpp"
#include "flex/model/model.hpp"

using namespace flex;

namespace {

// The controller's outputs the transition reads: x~ and the joint-space damping.
control::ControllerData data_with(const model::Model& m, double error_z_m, double damping_Nms) {
  control::ControllerData d(m);
  d.pose_error = model::Vector6::Zero();
  d.pose_error[2] = error_z_m;
  d.joint_damping = damping_Nms * model::MatrixJ::Identity(m.n, m.n);
  return d;
}

model::Model one_joint_model() {
  model::Model m;
  m.n = 1;
  return m;
}

// A 1 kHz node, K0 = 1000 (N/m, Nm/rad) on every axis.
struct Setup {
  model::Model m = one_joint_model();
  control::ImpedanceParams p;
  model::Matrix6 k0 = 1000.0 * model::Matrix6::Identity();
  model::VectorJ still = model::VectorJ::Zero(1);
  Setup() { p.period_s = 1e-3; }
};

}  // namespace

TEST_CASE("stiffness transition: s moves at most max_rate_per_s, a full tank pays the stiffening", "[unit][control]") {
  Setup su;
  const auto& m = su.m;
  auto& p = su.p;
  const auto& k0 = su.k0;
  const auto& still = su.still;
  control::StiffnessTransition t(k0, {1.0, 10.0});
  // Fill the tank: 1 Nms/rad at 10 rad/s dissipates 100 W, 0.1 J per cycle, 100 cycles to 10 J.
  model::VectorJ fast(1);
  fast[0] = 10.0;
  for (int k = 0; k < 100; ++k) t.update(data_with(m, 0.0, 1.0), fast, p);
  CHECK(t.tank_J() == Approx(10.0));
  t.request(2.0 * k0);
  int cycles = 0;
  while (!t.done() && cycles < 5000) {
    const double before = t.progress();
    t.update(data_with(m, 0.01, 0.0), still, p);
    CHECK(t.progress() - before <= 1e-3 + 1e-12);
    ++cycles;
  }
  CHECK(cycles == 1000);  // 1 s at the rate limit
  CHECK(p.cartesian_stiffness(2, 2) == Approx(2000.0));
  // The energy: 1/2 x~^T (K1 - K0) x~ = 1/2 1000 0.01^2 = 0.05 J drawn.
  CHECK(t.injected_J() == Approx(0.05).epsilon(1e-9));
  CHECK(t.tank_J() == Approx(10.0 - 0.05).epsilon(1e-9));
}

TEST_CASE("stiffness transition: an empty tank holds a stiffening in static contact, a softening refills it", "[unit][control]") {
  Setup su;
  const auto& m = su.m;
  auto& p = su.p;
  const auto& k0 = su.k0;
  const auto& still = su.still;
  control::StiffnessTransition t(k0, {1.0, 1.0});
  t.request(2.0 * k0);
  for (int k = 0; k < 2000; ++k) t.update(data_with(m, 0.01, 1.0), still, p);
  CHECK(t.progress() == 0.0);  // nothing dissipated, nothing to pay with
  CHECK(p.cartesian_stiffness(2, 2) == Approx(1000.0));
  t.request(0.5 * k0);
  for (int k = 0; k < 2000; ++k) t.update(data_with(m, 0.01, 1.0), still, p);
  CHECK(t.done());
  CHECK(p.cartesian_stiffness(2, 2) == Approx(500.0));
  CHECK(t.tank_J() == Approx(0.5 * 500.0 * 0.01 * 0.01).epsilon(1e-9));  // what the softening released
}

TEST_CASE("stiffness transition: a non-positive rate or a negative tank is refused", "[unit][control]") {
  const model::Matrix6 k = model::Matrix6::Identity();
  CHECK_THROWS_AS(control::StiffnessTransition(k, {0.0, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(control::StiffnessTransition(k, {1.0, -1.0}), std::invalid_argument);
}
