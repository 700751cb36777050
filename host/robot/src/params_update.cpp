#include "flex/robot/params_update.hpp"

#include <exception>

#include "flex/common/joint_params.hpp"
#include "flex/robot/board_setup.hpp"

namespace flex::robot {

ParamsUpdate update_params(const Robot& running, const std::string& candidate_path,
                           const std::vector<std::string>& overrides, control::ImpedanceParams& active) {
  try {
    const Robot candidate = load_robot(candidate_path, overrides);
    const auto& a = running.config;
    const auto& b = candidate.config;
    if (b.urdf_path != a.urdf_path || b.base_link != a.base_link || b.tip_link != a.tip_link ||
        candidate.model.joint_names != running.model.joint_names) {
      return {false, candidate_path + ": another robot (URDF, chain or joints differ); nothing is applied"};
    }
    if (b.joint_rate_hz != a.joint_rate_hz || b.node_rate_hz != a.node_rate_hz || b.bus.format != a.bus.format) {
      return {false, candidate_path + ": the rates or the bus format differ (they need a restart); nothing is applied"};
    }
    control::ImpedanceParams next = node_params(candidate);  // throws on any design violation
    for (std::size_t i = 0; i < a.joints.size(); ++i) {
      const TorqueLoopParams &p = a.joints[i].torque_loop, &q = b.joints[i].torque_loop;
      bool differs = false;
      for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) differs = differs || p.*f.member != q.*f.member;
      if (differs) {
        return {false, candidate_path + ": joint " + a.joints[i].name +
                           "'s torque loop differs (the boards' parameters: parameter frames, not a node reload); nothing is applied"};
      }
    }
    active = std::move(next);
    return {true, {}};
  } catch (const std::exception& e) {
    return {false, e.what()};
  }
}

}  // namespace flex::robot
