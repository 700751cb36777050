#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "command.hpp"
#include "flex/common/joint_params.hpp"
#include "flex/scenarios/json_matrix.hpp"
#include "flex/io/numbers.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/model/urdf_loader.hpp"
#include "flex/robot/robot.hpp"

namespace flex::cli {

using scenarios::json_rows;
using scenarios::json_vector;

namespace {

// "a,b,c" -> vector of n finite numbers, or an argument error naming the option.
model::VectorJ parse_vector(const std::string& text, int n, const std::string& option) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string field = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto value = io::parse_double(field);
    if (!value || !is_finite(*value)) throw CLI::ValidationError(option, "'" + field + "' is not a finite number");
    values.push_back(*value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (static_cast<int>(values.size()) != n) {
    throw CLI::ValidationError(option, std::to_string(values.size()) + " values for a model with " + std::to_string(n) + " joints");
  }
  model::VectorJ v(n);
  for (int i = 0; i < n; ++i) v[i] = values[static_cast<std::size_t>(i)];
  return v;
}

// The model: the URDF given, or the one a robot config names (its chain's base and tip unless
// --base or --tip say otherwise).
model::Model load_model(const std::string& urdf, const std::string& config, const std::vector<std::string>& sets,
                        const std::string& base, const std::string& tip) {
  if (!urdf.empty()) return model::load_urdf(urdf, base, tip);
  const robot::Robot robot = robot::load_robot(config, sets);
  if (base.empty() && tip.empty()) return robot.model;
  return model::load_urdf(robot.config.urdf_path, base.empty() ? robot.config.base_link : base,
                          tip.empty() ? robot.config.tip_link : tip);
}

}  // namespace

void add_model_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("model", "Inspect a robot model: pose, Jacobian, M, g, C qd, V_g at q (and the inverse dynamics at qdd)");
  struct Options {
    std::string urdf, config, base, tip, q, qd, qdd;
    std::vector<std::string> sets;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* urdf = cmd->add_option("--urdf", o->urdf, "URDF file (default: the one --config names)");
  auto* config = cmd->add_option("--config", o->config, "ROBOT.yaml whose URDF and chain to use (default: the project's lwr7)");
  urdf->excludes(config);
  add_set_option(cmd, o->sets);
  cmd->add_option("--base", o->base, "base link (default: the config's, or the URDF's root link)");
  cmd->add_option("--tip", o->tip, "tip link (default: the config's, or the end of the URDF's chain)");
  cmd->add_option("--q", o->q, "joint positions q1,...,qn (rad)")->required();
  cmd->add_option("--qd", o->qd, "joint velocities qd1,...,qdn (rad/s); zeros when absent");
  cmd->add_option("--qdd", o->qdd, "joint accelerations (rad/s^2): adds the inverse dynamics M qdd + C qd + g (RNEA)");
  cmd->add_flag("--json", o->json, "print one JSON object (the only output format)");
  cmd->callback([o, urdf, &action] {
    if (!o->sets.empty() && !o->urdf.empty()) throw CLI::ExcludesError("--set", urdf->get_name());
    action = [o] {
      const model::Model m = load_model(o->urdf, o->config, o->sets, o->base, o->tip);
      model::Data data(m);
      const model::VectorJ q = parse_vector(o->q, m.n, "--q");
      const model::VectorJ qd = o->qd.empty() ? model::VectorJ(model::VectorJ::Zero(m.n))
                                              : parse_vector(o->qd, m.n, "--qd");
      nlohmann::json out;
      out["n"] = m.n;
      out["base"] = m.base_link;
      out["tip"] = m.tip_link;
      out["joints"] = m.joint_names;
      out["pose"] = json_rows(model::forward_kinematics(m, data, q).matrix());
      out["jacobian"] = json_rows(model::jacobian(m, data, q));
      out["mass_matrix"] = json_rows(model::crba(m, data, q));
      out["gravity"] = json_vector(model::gravity(m, data, q));
      out["coriolis"] = json_vector(model::coriolis(m, data, q, qd));
      out["nonlinear_effects"] = json_vector(model::nonlinear_effects(m, data, q, qd));
      if (!o->qdd.empty()) out["inverse_dynamics"] = json_vector(model::rnea(m, data, q, qd, parse_vector(o->qdd, m.n, "--qdd")));
      out["potential_energy"] = model::potential_energy(m, data, q);
      out["kinetic_energy"] = model::kinetic_energy(m, data, q, qd);
      std::cout << out.dump() << "\n";
      return 0;
    };
  });
}

}  // namespace flex::cli
