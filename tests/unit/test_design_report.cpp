// flexctl design's report as library code (scenarios/design_report.hpp): its figures are the
// design's own (K_x of impedance_params, D_x and condition (18) as the simulated loop applies
// them), the double diagonalization gives the commanded damping ratios, the iiwa14 reports too.
#include <catch2/catch.hpp>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/design/damping.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/robot/controller_setup.hpp"
#include "flex/scenarios/design_report.hpp"

using namespace flex;

namespace {

model::Matrix6 matrix6(const nlohmann::json& rows) {
  model::Matrix6 m;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) m(r, c) = rows.at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c)).get<double>();
  return m;
}

}  // namespace

TEST_CASE("design report: its figures are the design's and the simulated loop's own", "[design-report]") {
  const robot::Robot robot = robot::load_robot();
  const nlohmann::json r = scenarios::design_report(robot);
  CHECK(r["robot"] == robot.config.name);
  CHECK(matrix6(r["cartesian_stiffness_Kx"]) == robot::impedance_params(robot).cartesian_stiffness);
  CHECK(matrix6(r["requested_link_stiffness"]) == robot::requested_link_stiffness(robot.config.controller));
  const control::ImpedanceParams applied = robot::node_params(robot);
  model::Data data(robot.model);
  const model::VectorJ theta0 = robot::equilibrium(robot.config);
  const model::Jacobian J = model::jacobian(robot.model, data, theta0);
  const model::Matrix6 dx = design::damping_from_inverse_mass(
      applied.damping_design, design::inverse_cartesian_mass(model::crba(robot.model, data, theta0), applied.desired_motor_inertia, J),
      applied.cartesian_stiffness, applied.damping_ratio, nullptr, applied.loop_correction);
  CHECK((matrix6(r["applied_in_loop"]["damping_Dx"]) - dx).norm() <= 1e-9 * dx.norm());
  CHECK(r["applied_in_loop"]["condition18_margin_Nms_per_rad"].get<double>() ==
        Approx(robot::condition18_margin_at_equilibrium(robot, applied)).epsilon(1e-9));
  const nlohmann::json& ratios = r["designs"]["double_diagonalization"]["damping_ratios"];
  REQUIRE(ratios.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) CHECK(ratios[i].get<double>() == Approx(applied.damping_ratio[static_cast<Eigen::Index>(i)]).epsilon(1e-9));
  CHECK(r["designs"]["factorization"]["condition18_margin_Nms_per_rad"].get<double>() > 0.0);
}

TEST_CASE("design report: another robot (the iiwa14) reports its own chain", "[design-report]") {
  const robot::Robot robot = robot::load_robot(FLEX_TEST_IIWA14_CONFIG);
  const nlohmann::json r = scenarios::design_report(robot);
  CHECK(r["robot"] == robot.config.name);
  CHECK(r["equilibrium_rad"].size() == static_cast<std::size_t>(robot.model.n));
  CHECK(matrix6(r["cartesian_stiffness_Kx"]) == robot::impedance_params(robot).cartesian_stiffness);
}
