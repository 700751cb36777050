// A control law behind one interface: the node (node_core.hpp) owns the cycle, the start-up, the
// supervision and the stop, and asks the law for the joint torques u once per node cycle. The
// paper's impedance law is one such law (ImpedanceLaw); a user's own is another (api/robot.hpp).
// Whatever a law returns, the boards' clamps and checks stay in force, and the node stops every
// joint safely, with the reason, when the law fails, throws or returns a value that is not finite.
#pragma once

#include <cstdint>

#include "flex/control/impedance_controller.hpp"
#include "flex/model/types.hpp"

namespace flex::node {

// What a law sees each cycle: the boards' latest reports (decoded from the wire, SI units).
struct RobotState {
  const model::VectorJ& theta;      // motor positions, link side, rad
  const model::VectorJ& theta_dot;  // their velocities, rad/s
  const model::VectorJ& tau;        // the joint torque sensors, Nm
  std::uint64_t cycle = 0;          // running cycles (0: the start-up's first command)
  double time_s = 0.0;              // cycle x the node's period
};

enum class LawStatus : std::uint8_t {
  kOk,
  kFailed,   // the law cannot give u (the impedance law: gbar did not converge)
  kOverran,  // the law took longer than its time budget (api::ControlOptions)
};

class ControlLaw {
 public:
  virtual ~ControlLaw() = default;
  // u (one value per joint, Nm, sized on entry) for this cycle; allocation-free.
  virtual LawStatus compute(const RobotState& state, model::VectorJ& u) = 0;
  // True once the law has nothing more to do: the runner ends the run (every joint disabled).
  virtual bool finished() const { return false; }
};

// The paper's law (control::compute: Cartesian (5) or joint (9) by params.mode) on the robot's model.
class ImpedanceLaw final : public ControlLaw {
 public:
  ImpedanceLaw(const model::Model& model, const control::ImpedanceParams& params, control::ControllerData& data)
      : model_(model), params_(params), data_(data) {}
  LawStatus compute(const RobotState& state, model::VectorJ& u) override {
    if (control::compute(model_, params_, data_, state.theta, state.theta_dot) != control::Status::kOk) return LawStatus::kFailed;
    u = data_.u;
    return LawStatus::kOk;
  }

 private:
  const model::Model& model_;
  const control::ImpedanceParams& params_;
  control::ControllerData& data_;
};

}  // namespace flex::node
