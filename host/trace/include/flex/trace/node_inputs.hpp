// The node's inputs that are not on the bus: its parameters (gains, set point, null space, limits:
// control::ImpedanceParams), from the node cycle they take effect on. flexctl sim writes them
// beside each CAN log (node_inputs.json) since a scenario moves the set point or uses other gains
// than the config's; `flexctl replay LOG --into node` applies them, so that the node's frames are
// recomputed from exactly what the simulated node had. Cycle k: the k-th node cycle of the log,
// counted from 0 (the start-up's two cycles are 0 and 1).
//
// The torque-loop set the simulated node wrote to each board at its start-up (boards, by joint
// from 1; the robot's own unless a run changed it, as one without torque feedback does): the
// configuration frames of the log are recomputed from it.
//
// node_inputs.json: {"format": "flexjoint node inputs 1", "changes": [{"cycle": K, "params": {..}}],
// "boards": [{KEY: VALUE, ..}, ..]}, the params keys of control::for_each_param, the boards' keys
// of kTorqueLoopFields (JOINT.yaml's); doubles printed to read back to the same bits; "boards"
// optional (absent in a log whose node configured no boards).
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "flex/common/joint_params.hpp"
#include "flex/control/impedance_controller.hpp"

namespace flex::trace {

struct NodeInputChange {
  std::uint64_t cycle = 0;
  control::ImpedanceParams params;
};

struct NodeInputs {
  std::vector<NodeInputChange> changes;  // by cycle, ascending
  std::vector<TorqueLoopParams> boards;  // joint j + 1's set at [j]; empty: no boards configured
  // Appends params as of `cycle` if they differ from the last change (or there is none).
  void record(std::uint64_t cycle, const control::ImpedanceParams& params);
  // The params in effect at `cycle` (changes[...] up to it), or nullptr before the first change.
  const control::ImpedanceParams* at(std::uint64_t cycle) const;
};

inline constexpr const char* kNodeInputsFile = "node_inputs.json";

bool same_params(const control::ImpedanceParams& a, const control::ImpedanceParams& b);
nlohmann::json to_json(const NodeInputs& inputs);
// Throws io::InputError (naming `source` and the key) for a malformed document; `shape` gives the
// sizes of the robot's vectors and matrices (a document of another robot is refused).
NodeInputs node_inputs_from_json(const nlohmann::json& j, const control::ImpedanceParams& shape, const std::string& source);
NodeInputs read_node_inputs(const std::string& path, const control::ImpedanceParams& shape);

}  // namespace flex::trace
