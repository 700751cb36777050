#include <catch2/catch.hpp>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "flex/control/impedance_controller.hpp"
#include "flex/design/condition18.hpp"
#include "flex/design/damping.hpp"
#include "flex/design/stiffness.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/robot/controller_setup.hpp"

using flex::model::Matrix6;
using flex::model::VectorJ;

namespace {

const flex::robot::Robot& lwr7() {
  static const auto r = flex::robot::load_robot();
  return r;
}

// The damping ratios of Lambda x'' + D x' + K x = 0, computed here and not by the design module:
// (Lambda s^2 + D s + K) v = 0 as the generalized problem [0 I; -K -D] z = s [I 0; 0 Lambda] z
// (Eigen's real QZ solver; Lambda is not inverted), zeta = -Re s / |s| of the root with Im s > 0
// of each mode. Requires every mode underdamped (6 complex pairs), ascending.
flex::model::Vector6 independent_damping_ratios(const Matrix6& lambda, const Matrix6& damping, const Matrix6& stiffness) {
  using Matrix12 = Eigen::Matrix<double, 12, 12>;
  Matrix12 a = Matrix12::Zero(), b = Matrix12::Zero();
  a.topRightCorner<6, 6>().setIdentity();
  a.bottomLeftCorner<6, 6>() = -stiffness;
  a.bottomRightCorner<6, 6>() = -damping;
  b.topLeftCorner<6, 6>().setIdentity();
  b.bottomRightCorner<6, 6>() = lambda;
  const Eigen::GeneralizedEigenSolver<Matrix12> qz(a, b, false);
  REQUIRE(qz.info() == Eigen::Success);
  std::vector<double> zeta;
  for (int i = 0; i < 12; ++i) {
    const std::complex<double> s = qz.eigenvalues()[i];
    if (s.imag() > 0.0) zeta.push_back(-s.real() / std::abs(s));
  }
  REQUIRE(zeta.size() == 6);
  std::sort(zeta.begin(), zeta.end());
  return Eigen::Map<const flex::model::Vector6>(zeta.data());
}

}  // namespace

TEST_CASE("design: (27) realizes the link stiffness that (26) predicts", "[design]") {
  const auto& robot = lwr7();
  flex::model::Data data(robot.model);
  const auto J = flex::model::jacobian(robot.model, data, flex::robot::equilibrium(robot.config));
  const VectorJ K = flex::robot::stiffness(robot.config);
  const Matrix6 requested = flex::robot::requested_link_stiffness(robot.config.controller);
  const Matrix6 kx = flex::design::cartesian_stiffness_for_link_stiffness(requested, J, K);
  CHECK((flex::design::link_stiffness_of(kx, J, K) - requested).norm() < 1e-9 * requested.norm());
  // Without the correction the link side is softer (the springs in series).
  CHECK(flex::design::link_stiffness_of(requested, J, K)(1, 1) < 0.9 * requested(1, 1));
  // A stiffness the springs cannot carry is refused with the condition named.
  Matrix6 too_stiff = requested * 100.0;
  CHECK_THROWS_WITH(flex::design::cartesian_stiffness_for_link_stiffness(too_stiff, J, K),
                    Catch::Contains("K_ex^-1 - J K^-1 J^T"));
  Matrix6 negative = requested;
  negative(0, 0) = -1.0;
  CHECK_THROWS_WITH(flex::design::cartesian_stiffness_for_link_stiffness(negative, J, K), Catch::Contains("K_ex"));
}

TEST_CASE("design: joint stiffness (25) and its checks", "[design]") {
  VectorJ ke(2), k(2);
  ke << 1000, 500;
  k << 10000, 10000;
  const VectorJ kt = flex::design::joint_stiffness_for_link_stiffness(ke, k);
  for (int i = 0; i < 2; ++i) CHECK(1.0 / (1.0 / kt[i] + 1.0 / k[i]) == Approx(ke[i]).epsilon(1e-12));
  ke[1] = 10000;
  CHECK_THROWS_WITH(flex::design::joint_stiffness_for_link_stiffness(ke, k), Catch::Contains("K - K_e must be > 0"));
}

TEST_CASE("design: double diagonalization gives exactly the commanded ratios, factorization nearly", "[design]") {
  const auto& robot = lwr7();
  flex::model::Data data(robot.model);
  const VectorJ theta = flex::robot::equilibrium(robot.config);
  const auto params = flex::robot::impedance_params(robot);
  const auto J = flex::model::jacobian(robot.model, data, theta);
  const Matrix6 lambda = flex::design::cartesian_mass(flex::model::crba(robot.model, data, theta), params.desired_motor_inertia, J);
  for (const double xi : {0.3, 0.7, 0.95}) {
    const flex::model::Vector6 ratios = flex::model::Vector6::Constant(xi);
    INFO("xi " << xi);
    const Matrix6 dd = flex::design::damping(flex::design::DampingDesign::kDoubleDiagonalization, lambda, params.cartesian_stiffness, ratios);
    // (35) promises exactly xi in every mode: equal up to the rounding of two eigensolvers.
    const auto measured = independent_damping_ratios(lambda, dd, params.cartesian_stiffness);
    for (int i = 0; i < 6; ++i) CHECK(measured[i] == Approx(xi).margin(1e-9));
    // And the module's own measurement agrees with this one.
    CHECK((flex::design::damping_ratios(lambda, dd, params.cartesian_stiffness) - measured).cwiseAbs().maxCoeff() < 1e-9);
    // In the modes of (Lambda, K_x) (V^T Lambda V = I, V^T K_x V = diag(omega^2)), D_x is diag(2 xi omega).
    const Eigen::GeneralizedSelfAdjointEigenSolver<Matrix6> modes(params.cartesian_stiffness, lambda);
    const Matrix6 v = modes.eigenvectors();
    const flex::model::Vector6 omega = modes.eigenvalues().cwiseSqrt();
    const Matrix6 modal = v.transpose() * dd * v;
    CHECK((modal - Matrix6(modal.diagonal().asDiagonal())).norm() < 1e-9 * modal.norm());
    for (int i = 0; i < 6; ++i) CHECK(modal(i, i) / (2.0 * omega[i]) == Approx(xi).epsilon(1e-9));
    // (34) is exact only where Lambda and K_x commute (below); otherwise it promises at most xi:
    // in modal coordinates a root s with unit eigenvector w solves s^2 + c s + w^* Omega^2 w = 0,
    // c = xi w^* (A K1 + K1 A) w <= 2 xi |A w| |K1 w| = 2 xi sqrt(w^* Omega^2 w) (Cauchy-Schwarz,
    // A = Lambda^1/2, K1 = K_x^1/2), so zeta <= xi. How far below: each mode's own share,
    // xi cos(angle(A v_i, K1 v_i)), computed here from the roots of Lambda and K_x; the coupled
    // roots stay between the worst of these and xi.
    const Matrix6 f = flex::design::damping(flex::design::DampingDesign::kFactorization, lambda, params.cartesian_stiffness, ratios);
    const auto measured_f = independent_damping_ratios(lambda, f, params.cartesian_stiffness);
    const Matrix6 root_lambda = Eigen::SelfAdjointEigenSolver<Matrix6>(lambda).operatorSqrt();
    const Matrix6 root_stiffness = Eigen::SelfAdjointEigenSolver<Matrix6>(params.cartesian_stiffness).operatorSqrt();
    std::vector<double> predicted;
    for (int i = 0; i < 6; ++i) {
      const flex::model::Vector6 a = root_lambda * v.col(i), k = root_stiffness * v.col(i);
      predicted.push_back(xi * a.dot(k) / (a.norm() * k.norm()));
    }
    const double worst_alignment = *std::min_element(predicted.begin(), predicted.end());
    CHECK(worst_alignment < xi);  // these modes are not aligned: the bound below is not the exact case
    for (int i = 0; i < 6; ++i) {
      INFO("mode " << i << ": " << measured_f[i] << ", worst modal share " << worst_alignment);
      CHECK(measured_f[i] <= xi + 1e-12);
      CHECK(measured_f[i] >= worst_alignment - 1e-12);
    }
  }
  // Where Lambda and K_x commute (K_x = c Lambda: A K1 = K1 A), (34) gives exactly xi too.
  {
    const Matrix6 commuting = 3.7e2 * lambda;  // any c > 0; 370 1/s^2 puts every mode at 19 rad/s, among the robot's
    const flex::model::Vector6 ratios = flex::model::Vector6::Constant(0.7);
    const Matrix6 f = flex::design::damping(flex::design::DampingDesign::kFactorization, lambda, commuting, ratios);
    const auto measured_f = independent_damping_ratios(lambda, f, commuting);
    for (int i = 0; i < 6; ++i) CHECK(measured_f[i] == Approx(0.7).margin(1e-9));
  }
  // The modal basis decouples both matrices.
  const auto basis = flex::design::modal_basis(lambda, params.cartesian_stiffness);
  CHECK((basis.Q * basis.Q.transpose() - lambda).norm() < 1e-9 * lambda.norm());
  CHECK((basis.Q * basis.stiffness.asDiagonal() * basis.Q.transpose() - params.cartesian_stiffness).norm() < 1e-9 * params.cartesian_stiffness.norm());
}

TEST_CASE("design: condition (18) margin", "[design]") {
  VectorJ d(2), ks(2);
  d << 10, 10;
  ks << 10, 10;
  flex::model::MatrixJ jd = flex::model::MatrixJ::Identity(2, 2) * 5.0;
  CHECK(flex::design::condition18_margin(d, ks, jd) == Approx(10.0));  // K_s = D: the margin is D
  ks << 10 + 2 * std::sqrt(10.0 * 5.0) * 1.1, 10;                     // just past the bound 4 D (J^T D_x J)
  CHECK(flex::design::condition18_margin(d, ks, jd) < 0.0);
  ks << 10 + 2 * std::sqrt(10.0 * 5.0) * 0.9, 10;
  CHECK(flex::design::condition18_margin(d, ks, jd) > 0.0);
}

TEST_CASE("controller: the spring force is the exact gradient of its potential", "[control]") {
  // At rest u = -d/dtheta (1/2 x~ K_x x~ + null-space spring - V_gbar): checks the quaternion
  // potential, its gradient T, the null-space term and V_gbar (gradient gbar) by central differences.
  const auto& robot = lwr7();
  auto params = flex::robot::impedance_params(robot);
  params.torque_limit_Nm.setConstant(robot.model.n, 1e9);
  params.torque_rate_limit_Nm_per_s = 1e12;
  VectorJ theta = flex::robot::equilibrium(robot.config);
  theta += VectorJ::LinSpaced(robot.model.n, 0.1, -0.2);  // tens of degrees off at the tip
  const VectorJ zero = VectorJ::Zero(robot.model.n);
  flex::control::ControllerData data(robot.model);
  REQUIRE(flex::control::compute(robot.model, params, data, theta, zero) == flex::control::Status::kOk);
  VectorJ gradient(robot.model.n);
  for (int i = 0; i < robot.model.n; ++i) {
    const double h = 1e-6;
    double v[2];
    for (int s = 0; s < 2; ++s) {
      VectorJ t = theta;
      t[i] += s == 0 ? h : -h;
      flex::control::ControllerData d(robot.model);
      REQUIRE(flex::control::compute(robot.model, params, d, t, zero) == flex::control::Status::kOk);
      v[s] = d.potential_J;  // spring potential - V_gbar, whose gradient is gbar
    }
    gradient[i] = (v[0] - v[1]) / (2 * h);
  }
  // d(potential)/dtheta = (spring gradient) - gbar = -(u - gbar) - gbar = -u.
  INFO("u = " << data.u.transpose() << "\ngradient = " << gradient.transpose());
  CHECK((gradient + data.u).norm() < 1e-5 * data.u.norm());
}

TEST_CASE("design: warm-started Jacobi agrees with Eigen's solver, and so does the damping", "[design]") {
  std::srand(7);
  flex::design::JacobiEigen6 jacobi;
  Matrix6 base = Matrix6::Random();
  base = base * base.transpose() + Matrix6::Identity();
  for (int k = 0; k < 200; ++k) {
    Matrix6 m = base + 1e-3 * k * Matrix6::Identity();
    m(0, 1) += 1e-4 * k;
    m(1, 0) += 1e-4 * k;
    const int sweeps = jacobi.compute(m);
    const Eigen::SelfAdjointEigenSolver<Matrix6> es(m);
    CHECK((jacobi.eigenvalues() - es.eigenvalues()).norm() < 1e-12 * m.norm());
    const Matrix6 v = jacobi.eigenvectors();
    CHECK((v * jacobi.eigenvalues().asDiagonal() * v.transpose() - m).norm() < 1e-12 * m.norm());
    CHECK((v.transpose() * v - Matrix6::Identity()).norm() < 1e-12);
    if (k > 0) CHECK(sweeps <= 3);  // warm: nearly diagonal already
  }
  const auto& robot = lwr7();
  flex::model::Data data(robot.model);
  const auto params = flex::robot::impedance_params(robot);
  flex::design::DampingWorkspace workspace;
  for (int k = 0; k < 50; ++k) {
    VectorJ theta = flex::robot::equilibrium(robot.config);
    theta[1] += 0.002 * k;
    const auto J = flex::model::jacobian(robot.model, data, theta);
    const Matrix6 lambda = flex::design::cartesian_mass(flex::model::crba(robot.model, data, theta), params.desired_motor_inertia, J);
    for (const auto d : {flex::design::DampingDesign::kDoubleDiagonalization, flex::design::DampingDesign::kFactorization}) {
      const Matrix6 warm = flex::design::damping(d, lambda, params.cartesian_stiffness, params.damping_ratio, &workspace);
      const Matrix6 cold = flex::design::damping(d, lambda, params.cartesian_stiffness, params.damping_ratio);
      CHECK((warm - cold).norm() < 1e-9 * cold.norm());
    }
  }
}

namespace {

// The delayed modal loop s^2 + b s e^(-s tau_v) + k e^(-s tau_x) = 0 (exact in the delays): its two
// dominant roots by Newton's method (the second deflated by the first), and the damping ratio a
// second-order fit would see, -(s1 + s2) / (2 sqrt(s1 s2)) (for a complex pair -Re s / |s|).
double delayed_damping_ratio(double k, double b, double tau_x, double tau_v, double xi) {
  using C = std::complex<double>;
  const double w = std::sqrt(k);
  const auto f = [&](C s) { return s * s + b * s * std::exp(-s * tau_v) + k * std::exp(-s * tau_x); };
  const auto df = [&](C s) {
    return 2.0 * s + b * std::exp(-s * tau_v) * (1.0 - s * tau_v) - k * tau_x * std::exp(-s * tau_x);
  };
  C r1(-0.7 * xi * w, 0.3 * w);
  for (int it = 0; it < 200; ++it) r1 -= f(r1) / df(r1);
  C r2 = std::conj(r1);
  if (std::abs(r1.imag()) < 1e-9 * w) {
    r2 = C(-1.5 * xi * w, 0.0);
    for (int it = 0; it < 200; ++it) r2 -= f(r2) * (r2 - r1) / (df(r2) * (r2 - r1) - f(r2));
  }
  return -(r1 + r2).real() / (2.0 * std::sqrt(std::abs(r1 * r2)));
}

}  // namespace

TEST_CASE("design: the delay correction gives the delayed loop its commanded damping ratio", "[design]") {
  // Lambda = I and a diagonal K_x: the modes are the axes, D_x = diag(b).
  flex::model::Vector6 k;
  k << 50.0, 800.0, 2500.0, 5000.0, 8000.0, 12000.0;  // omega 7 to 110 rad/s, as the default robot's
  const Matrix6 stiffness = k.asDiagonal();
  // The default loop: 1 kHz node, one cycle in flight, 3 kHz joints, 600 Hz velocity filter.
  const double pole = std::exp(-2.0 * M_PI * 600.0 / 3000.0);
  const auto delays = flex::design::loop_correction(flex::design::LoopCorrectionMode::kDelay, 1e-3, 1, 1.0 / 3000, pole);
  CHECK(delays.position_delay_s == Approx(1.5e-3));
  CHECK(delays.velocity_delay_s == Approx(1.5e-3 + (0.5 + pole / (1 - pole)) / 3000));
  const auto none = flex::design::loop_correction(flex::design::LoopCorrectionMode::kNone, 1e-3, 1, 1.0 / 3000, pole);
  CHECK(none.position_delay_s == 0.0);
  CHECK(none.velocity_delay_s == 0.0);
  for (const double xi : {0.7, 1.0}) {
    const flex::model::Vector6 ratios = flex::model::Vector6::Constant(xi);
    const auto design = flex::design::DampingDesign::kDoubleDiagonalization;
    const Matrix6 corrected =
        flex::design::damping_from_inverse_mass(design, Matrix6::Identity(), stiffness, ratios, nullptr, delays);
    const Matrix6 plain = flex::design::damping_from_inverse_mass(design, Matrix6::Identity(), stiffness, ratios, nullptr, none);
    CHECK((corrected - Matrix6(corrected.diagonal().asDiagonal())).norm() < 1e-9 * corrected.norm());
    for (int i = 0; i < 6; ++i) {
      INFO("xi " << xi << ", omega " << std::sqrt(k[i]));
      CHECK(plain(i, i) == Approx(2.0 * xi * std::sqrt(k[i])).epsilon(1e-9));  // (35)
      const double tx = delays.position_delay_s, tv = delays.velocity_delay_s;
      // First order in the delays: within 0.02 up to omega tau_v ~ 0.15, 0.04 at 0.2.
      const double tolerance = std::sqrt(k[i]) * tv <= 0.15 ? 0.02 : 0.04;
      CHECK(std::abs(delayed_damping_ratio(k[i], corrected(i, i), tx, tv, xi) - xi) < tolerance);
      // Uncorrected, the delays over-damp the fast modes, most visibly near critical damping.
      if (xi == 1.0 && k[i] >= 2500.0) CHECK(delayed_damping_ratio(k[i], plain(i, i), tx, tv, xi) - xi > 0.05);
    }
  }
}

TEST_CASE("design: a violated condition (18) is an error that names it, and nothing is applied", "[design]") {
  auto robot = lwr7();
  CHECK(flex::robot::condition18_margin_at_equilibrium(robot, flex::robot::impedance_params(robot)) > 0.0);
  robot.config.joints[6].torque_loop.torque_derivative_gain_Nms_per_rad = 40.0;  // far above D = 1.8
  CHECK_THROWS_WITH(flex::robot::impedance_params(robot), Catch::Contains("condition (18) does not hold") &&
                                                              Catch::Contains("nothing is applied"));
  // Without null-space damping J^T D_x J is singular for 7 joints: (18) then needs K_s = D.
  auto no_nullspace = lwr7();
  no_nullspace.config.controller.nullspace_damping_Nms_per_rad = 0.0;
  no_nullspace.config.joints[0].torque_loop.torque_derivative_gain_Nms_per_rad *= 2.0;
  CHECK_THROWS_WITH(flex::robot::impedance_params(no_nullspace), Catch::Contains("condition (18)"));
}
