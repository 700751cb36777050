// Scope captures of a joint board (flex/firmware/joint_app.hpp, "Scope"): assembled from the
// board's scope frames, kept as a JSON file, and recomputed bit for bit by the torque loop of
// eq. (17) (fw::TorqueLoop, the firmware source) from the capture's inputs and the tau'
// estimator's state at its start.
//
// File (JSON): {"format": "flexjoint-scope-1", "joint": N, "ticks": K, "trigger": "now",
//   "estimator": {"previous_tau_raw": i, "tau_dot_raw": i, "has_previous": b},
//   "formats": {...}, "records": [[tau_raw, u_raw, tau_m_raw], ...]}   (raw Q10.21 torques)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "flex/common/joint_params.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::trace {

struct ScopeCapture {
  int joint = 1;
  std::string trigger = "now";
  protocol::ScopeStatusMsg header;  // the upload's status: count and the estimator's start state
  std::vector<protocol::ScopeRecord> records;
};

// Collects an upload: the status that opens it (phase complete), then the data frames in order.
class ScopeAssembler {
 public:
  explicit ScopeAssembler(int joint) : joint_(joint) {}
  // Feed every message of the node inbox; true once the capture is whole.
  bool feed(const protocol::NodeInbox::Message& m);
  bool complete() const { return started_ && static_cast<int>(capture_.records.size()) >= capture_.header.captured; }
  const ScopeCapture& capture() const { return capture_; }
  std::uint64_t out_of_order() const { return out_of_order_; }

 private:
  int joint_;
  bool started_ = false;
  ScopeCapture capture_;
  std::uint64_t out_of_order_ = 0;
};

void write_scope_file(const std::string& path, const ScopeCapture& c);
ScopeCapture read_scope_file(const std::string& path);  // throws io::InputError naming the file and the problem

struct ScopeReplayResult {
  std::uint64_t ticks = 0;
  bool bit_exact = false;
  std::string first_mismatch;  // "tick k: recorded tau_m raw a, computed b"
};
// params: the joint's torque loop (JOINT.yaml); throws std::invalid_argument if they are invalid.
ScopeReplayResult replay_scope(const ScopeCapture& c, const TorqueLoopParams& params);

}  // namespace flex::trace
