#include "flex/robot/model_checks.hpp"

#include <sstream>

#include "flex/io/input_error.hpp"
#include "flex/io/joint_numbering.hpp"
#include "flex/io/numbers.hpp"

namespace flex::robot {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string degrees(double rad, int decimals) { return io::format_fixed(rad * 180.0 / kPi, decimals); }

std::string chain_of(const io::RobotConfig& config) {
  return "the chain " + config.base_link + " -> " + config.tip_link + " of " + config.urdf_path;
}

}  // namespace

void check_config_against_model(const io::RobotConfig& config, const model::Model& model) {
  if (static_cast<int>(config.joints.size()) != model.n) {
    throw io::InputError(config.where("joints"), std::to_string(config.joints.size()) + " joints in 'joints', but " + chain_of(config) +
                                                     " has " + std::to_string(model.n));
  }
  for (std::size_t i = 0; i < config.joints.size(); ++i) {
    const std::string& name = config.joints[i].name;
    const std::string& urdf_name = model.joint_names[i];
    if (name != urdf_name) {
      throw io::InputError(config.where(io::joint_path(i) + ".name"),
                           io::joint_label(i) + " is named '" + name + "', but joint " + std::to_string(i + 1) + " of " + chain_of(config) +
                               " is '" + urdf_name + "' (the config lists the chain's joints in order, from the base)");
    }
  }
  const auto& theta0 = config.controller.equilibrium_rad;
  for (std::size_t i = 0; i < theta0.size() && i < config.joints.size(); ++i) {
    const double lower = model.lower_limit_rad[i], upper = model.upper_limit_rad[i];
    if (theta0[i] >= lower && theta0[i] <= upper) continue;
    const std::string entry = "controller.equilibrium_rad[" + std::to_string(i) + "]";
    throw io::InputError(config.where(entry),
                         "joint " + std::to_string(i + 1) + " (" + entry + "): the equilibrium " + io::format_double(theta0[i]) + " rad (" +
                             degrees(theta0[i], 1) + " deg) is outside the URDF's limits of " + model.joint_names[i] + ", [" +
                             io::format_fixed(lower, 4) + ", " + io::format_fixed(upper, 4) + "] rad ([" + degrees(lower, 1) + ", " + degrees(upper, 1) +
                             "] deg, " + config.urdf_path + "); the controller would pull the arm against its limit");
  }
}

}  // namespace flex::robot
