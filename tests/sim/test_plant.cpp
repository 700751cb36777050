#include <catch2/catch.hpp>
#include <cmath>
#include <iomanip>

#include "flex/model/equilibrium.hpp"
#include "flex/robot/robot.hpp"
#include "flex/sim/contacts.hpp"
#include "flex/sim/plant.hpp"
#include "flex/sim/sensors.hpp"

using flex::model::VectorJ;
using flex::sim::Plant;
using flex::sim::PlantState;

namespace {

PlantState at_rest(const VectorJ& q) {
  PlantState s;
  s.q = q;
  s.theta = q;
  s.qd.setZero(q.size());
  s.theta_d.setZero(q.size());
  return s;
}

// A pose away from any equilibrium: released, the arm swings through several rad/s.
VectorJ release_pose() {
  VectorJ q(7);
  q << 0.3, 0.8, -0.4, -1.2, 0.5, 0.9, -0.2;
  return q;
}

const flex::robot::Robot& lwr7() {
  static const auto robot = flex::robot::load_robot();
  return robot;
}

flex::sim::PlantParams lossless() {
  auto params = flex::robot::plant_params(lwr7().config);
  for (auto& j : params.joints) {
    j.damping_Nms_per_rad = 0.0;
    j.viscous_friction_Nms_per_rad = 0.0;
    j.coulomb_friction_Nm = 0.0;
  }
  return params;
}

}  // namespace

TEST_CASE("plant: without damping, friction or control the energy drifts by at most 1e-6 in 10 s",
          "[plant]") {
  // Released from rest with the motors unpowered and unbraked: the arm falls and swings at up to
  // ~8 rad/s for 10 s. Eight plant steps per 3 kHz torque-loop tick (h = 1/24 kHz); the error of
  // the second-order integrator falls with h^2 (measured: 2.5e-5 at one step per tick, 1.5e-6
  // at four, 3.8e-7 at eight).
  Plant plant(lwr7().model, lossless());
  plant.reset(at_rest(release_pose()));
  const double e0 = plant.energy().total();
  const double h = 1.0 / (8.0 * lwr7().config.joint_rate_hz);
  double worst = 0.0;
  double max_kinetic = 0.0;
  for (int k = 0; k < static_cast<int>(std::lround(10.0 / h)); ++k) {
    plant.step(h);
    if (k % 80 == 0) {
      const auto e = plant.energy();
      worst = std::max(worst, std::abs(e.total() - e0));
      max_kinetic = std::max(max_kinetic, e.link_kinetic_J + e.motor_kinetic_J);
    }
  }
  INFO("E0 = " << e0 << " J, max |E - E0| = " << worst << " J (relative " << worst / std::abs(e0)
               << "), max kinetic " << max_kinetic << " J");
  CHECK(max_kinetic > 10.0);  // it really moved
  CHECK(worst <= 1e-6 * std::abs(e0));
}

TEST_CASE("plant: with joint damping and friction the energy never increases", "[plant]") {
  Plant plant(lwr7().model, flex::robot::plant_params(lwr7().config));
  plant.reset(at_rest(release_pose()));
  const double h = 1.0 / lwr7().config.joint_rate_hz;
  double previous = plant.energy().total();
  const double e0 = previous;
  double largest_increase = -1e300;
  for (int k = 0; k < static_cast<int>(5.0 / h); ++k) {
    plant.step(h);
    const double e = plant.energy().total();
    largest_increase = std::max(largest_increase, e - previous);
    previous = e;
  }
  INFO("largest per-step increase " << largest_increase << " J, E0 " << e0 << " J, final " << previous);
  CHECK(previous < e0 - 1.0);            // it dissipated
  CHECK(largest_increase <= 1e-9 * e0);  // never increased (beyond rounding)
}

TEST_CASE("plant: with the motors braked the links settle where K (theta - q) = g(q)", "[plant]") {
  const auto& robot = lwr7();
  Plant plant(robot.model, flex::robot::plant_params(robot.config));
  for (int i = 0; i < robot.model.n; ++i) plant.set_brake(i, true);
  plant.reset(at_rest(release_pose()));
  const double h = 1.0 / robot.config.joint_rate_hz;
  for (int k = 0; k < static_cast<int>(8.0 / h); ++k) plant.step(h);
  const auto& s = plant.state();
  CHECK((s.theta - release_pose()).norm() == 0.0);  // braked motors do not move
  flex::model::Data data(robot.model);
  VectorJ q_eq = s.theta;
  const auto result = flex::model::link_equilibrium(robot.model, data, flex::robot::stiffness(robot.config), s.theta, q_eq);
  REQUIRE(result.converged);
  const VectorJ spring = plant.joint_torque();
  const VectorJ g = flex::model::gravity(robot.model, data, s.q);
  INFO("|q - q_eq| = " << (s.q - q_eq).cwiseAbs().maxCoeff() << " rad, |K(theta-q) - g| = "
                       << (spring - g).cwiseAbs().maxCoeff() << " Nm, |qd| = " << s.qd.norm());
  CHECK((s.q - q_eq).cwiseAbs().maxCoeff() < 1e-7);
  CHECK((spring - g).cwiseAbs().maxCoeff() < 1e-3);
  CHECK(s.qd.norm() < 1e-5);
}

TEST_CASE("plant: deterministic, the same inputs give the same bits", "[plant]") {
  const auto run = [] {
    Plant plant(lwr7().model, flex::robot::plant_params(lwr7().config));
    plant.reset(at_rest(release_pose()));
    VectorJ tau_m = VectorJ::Constant(7, 3.0);
    plant.set_motor_torque(tau_m);
    for (int k = 0; k < 3000; ++k) plant.step(1.0 / 3000);
    return plant.state();
  };
  const auto a = run();
  const auto b = run();
  CHECK(a.q == b.q);
  CHECK(a.theta_d == b.theta_d);
}

TEST_CASE("plant: a stiff surface pushes, never pulls, and holds the tip at its stiffness", "[plant][contact]") {
  // The motors braked at theta0 = q0, the springs unloaded at the start; a floor (1e6 N/m,
  // 2000 Ns/m) at the tip's height there. Gravity pulls the links down through the springs and
  // the floor stops the tip: at rest the floor carries the force F* of the static balance
  //   K (theta0 - q) = g(q) - J_v(q)^T n F,   F = k_s d(q),   d = n . (floor - tip(q)),
  // solved here from the model alone (no plant): for a given F the links settle by the
  // contraction q <- theta0 - K^-1 (g(q) - J_v^T n F), and F is the root of k_s d(q(F)) - F.
  const auto& robot = lwr7();
  const auto params = flex::robot::plant_params(robot.config);
  Plant plant(robot.model, params);
  const VectorJ theta0 = release_pose();
  plant.reset(at_rest(theta0));
  for (int i = 0; i < robot.model.n; ++i) plant.set_brake(i, true);
  const Eigen::Vector3d floor_point = plant.tip_pose().translation();
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  constexpr double kSurface_N_per_m = 1e6, kSurfaceDamping_Ns_per_m = 2000.0;
  flex::sim::StiffSurface floor(floor_point, n, kSurface_N_per_m, kSurfaceDamping_Ns_per_m);
  plant.set_tip_force(&floor);

  VectorJ K(robot.model.n);
  for (int i = 0; i < robot.model.n; ++i) K[i] = params.joints[static_cast<std::size_t>(i)].stiffness_Nm_per_rad;
  flex::model::Data data(robot.model);
  const auto links_under = [&](double force_N) {
    VectorJ q = theta0;
    for (int it = 0; it < 200; ++it) {
      const VectorJ tau = flex::model::gravity(robot.model, data, q) -
                          flex::model::jacobian(robot.model, data, q).topRows<3>().transpose() * n * force_N;
      const VectorJ next = theta0 - tau.cwiseQuotient(K);
      const double step = (next - q).cwiseAbs().maxCoeff();
      q = next;
      if (step < 1e-15) break;
    }
    return q;
  };
  const auto depth_under = [&](double force_N) {
    return n.dot(floor_point - flex::model::forward_kinematics(robot.model, data, links_under(force_N)).translation());
  };
  // Without the floor the tip would sink below it: the floor must carry something.
  REQUIRE(depth_under(0.0) > 0.0);
  double f0 = 0.0, r0 = kSurface_N_per_m * depth_under(f0) - f0;
  double f1 = 10.0, r1 = kSurface_N_per_m * depth_under(f1) - f1;
  for (int it = 0; it < 50 && r1 != r0 && std::abs(r1) > 1e-12; ++it) {  // secant: r is nearly linear in F
    const double f2 = f1 - r1 * (f1 - f0) / (r1 - r0);
    f0 = f1, r0 = r1, f1 = f2, r1 = kSurface_N_per_m * depth_under(f1) - f1;
  }
  const double force_static_N = f1;
  const double depth_static_m = force_static_N / kSurface_N_per_m;

  const double h = 1.0 / (4.0 * robot.config.joint_rate_hz);
  double min_force = 1e300;
  bool touched = false;
  for (int k = 0; k < static_cast<int>(4.0 / h); ++k) {
    plant.step(h);
    if (floor.in_contact()) {
      touched = true;
      min_force = std::min(min_force, plant.tip_wrench()[2]);
    }
    CHECK(std::isfinite(plant.state().q.norm()));
  }
  REQUIRE(touched);
  CHECK(min_force >= 0.0);  // never pulls
  CHECK(floor.in_contact());
  CHECK(plant.tip_wrench().head<2>().norm() == 0.0);
  CHECK(plant.tip_wrench().tail<3>().norm() == 0.0);
  const double force_N = plant.tip_wrench()[2];
  const double depth_m = n.dot(floor_point - plant.tip_pose().translation());
  const double speed_m_per_s = n.dot(plant.tip_twist().head<3>());
  INFO(std::setprecision(12) << "static F* " << force_static_N << " N, d* " << depth_static_m << " m; plant F " << force_N
                             << " N, d " << depth_m << " m, tip speed " << speed_m_per_s << " m/s");
  // At rest after 4 s (the joint dampers and the floor's damper have taken the motion out).
  REQUIRE(plant.state().qd.norm() < 1e-5);
  // Held at the surface's stiffness: d = F / k_s; at rest the damper adds only D_s |v| to F
  // (1 pm of slack for the rounding of the tip's coordinates, ~0.5 m).
  CHECK(std::abs(depth_m - force_N / kSurface_N_per_m) <= kSurfaceDamping_Ns_per_m * std::abs(speed_m_per_s) / kSurface_N_per_m + 1e-12);
  // And F is the static balance of springs, gravity and floor: the residual motion (|q'| below
  // 1e-5 rad/s through dampers of a few Nms/rad) leaves dynamic forces below 1e-6 of F*.
  CHECK(force_N == Approx(force_static_N).epsilon(1e-6));
  CHECK(depth_m == Approx(depth_static_m).epsilon(1e-6));
}

TEST_CASE("contact models: hand profile and grasp", "[contact]") {
  flex::sim::HandForceProfile push({{0.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(20, 0, 0)}, {2.0, Eigen::Vector3d::Zero()}});
  CHECK(push.force_at(0.5).x() == Approx(10.0));
  CHECK(push.force_at(1.5).x() == Approx(10.0));
  CHECK(push.force_at(5.0).x() == 0.0);
  flex::sim::HandGrasp grasp({{0.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(0.1, 0, 0)}}, 500.0, 20.0);
  Eigen::Isometry3d at_origin = Eigen::Isometry3d::Identity();
  const auto w = grasp.wrench(0.5, at_origin, flex::model::Vector6::Zero());
  CHECK(w[0] == Approx(500.0 * 0.05 + 20.0 * 0.1));
  CHECK_THROWS(flex::sim::HandForceProfile({{1.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d::Zero()}}));
}

TEST_CASE("sensors: encoder resolution and torque noise statistics as configured", "[sensors]") {
  flex::sim::SensorParams p;
  p.gear_ratio = 160.0;
  p.encoder_counts_per_rev = 4096.0;
  p.torque_noise_Nm = 0.15;
  p.torque_resolution_Nm = 600.0 / 65536.0;
  p.torque_offset_Nm = 0.4;
  flex::sim::JointSensors sensors(p, 42);
  const double step = 2.0 * M_PI / (160.0 * 4096.0);
  CHECK(sensors.encoder_step_rad() == Approx(step));
  CHECK(sensors.encoder_rad(0.49 * step) == 0.0);
  CHECK(sensors.encoder_rad(0.51 * step) == Approx(step));
  CHECK(sensors.encoder_counts(-1.0) == std::llround(-1.0 / step));
  double sum = 0.0, sum_sq = 0.0;
  const int samples = 200000;
  for (int k = 0; k < samples; ++k) {
    const double v = sensors.torque_Nm(12.0);
    const double lsb_multiple = v / p.torque_resolution_Nm;
    REQUIRE(std::abs(lsb_multiple - std::round(lsb_multiple)) < 1e-6);  // on the ADC grid
    sum += v;
    sum_sq += v * v;
  }
  const double mean = sum / samples;
  const double sd = std::sqrt(sum_sq / samples - mean * mean);
  CHECK(mean == Approx(12.4).margin(0.002));     // offset; standard error 0.15 / sqrt(2e5) = 3e-4
  CHECK(sd == Approx(std::sqrt(0.15 * 0.15 + p.torque_resolution_Nm * p.torque_resolution_Nm / 12.0)).epsilon(0.01));
  flex::sim::JointSensors same(p, 42);
  flex::sim::JointSensors other(p, 43);
  flex::sim::JointSensors again(p, 42);
  CHECK(same.torque_Nm(1.0) == again.torque_Nm(1.0));
  CHECK(same.torque_Nm(1.0) != other.torque_Nm(1.0));
}
