// Torque-loop parameters as a commissioning tool names them: the keys of JOINT.yaml
// (kTorqueLoopFields), KEY=VALUE changes checked whole before anything is sent, and the set as the
// wire carries it (binary32: as_binary32, joint_params_record.hpp).
#pragma once

#include <string>
#include <vector>

#include "flex/boards/board_client.hpp"
#include "flex/common/joint_params.hpp"
#include "flex/node/board_configurator.hpp"

namespace flex::boards {

std::vector<std::string> param_keys();  // in the list's order
// The field of a key; throws std::invalid_argument naming the known keys.
const TorqueLoopFieldInfo& field_named(const std::string& key);

struct ParamChange {
  ParamValues values;      // in the order given
  TorqueLoopParams after;  // `before` with the values (as written: binary32)
};
// KEY=VALUE texts against the set in force. Throws std::invalid_argument for a malformed text, an
// unknown key, a value that is not a number, a key given twice, or a set the board's rules refuse
// (the rule, describe(ParamStatus), and the key it blames).
ParamChange parse_changes(const std::vector<std::string>& texts, const TorqueLoopParams& before);

// A value the wire carried as binary32, as the shortest decimal that reads back to the same
// binary32 (0.32, not 0.3199999928474426): what a person wrote, and exact for the board.
double binary32_decimal(double v);

// Every field of p, for a write that leaves nothing of the board's old set.
ParamValues all_fields(const TorqueLoopParams& p);

// A failed configuration of the boards at a node's start-up, by joint and reason (the key and the
// board's rule for a refusal, both CRCs for a mismatch).
std::string configuration_text(const node::ConfigResult& c);

}  // namespace flex::boards
