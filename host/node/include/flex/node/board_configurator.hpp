// The node's start-up configuration of its boards (protocol 1.3): for each joint, where its
// parameter stream stands (the stream counters page), every torque-loop parameter of the robot
// staged and the set committed, then the board's configuration CRC read back and compared with
// the CRC of the robot's set as the wire carries it (as_binary32). The joints go in parallel,
// one request in flight per joint and node cycle; an answer that does not come is asked for
// again, up to `retries` times. NodeCore enables nothing until every board is configured; a
// refusal (by rule), a silent board or a CRC that differs ends the start-up with its reason.
// Fixed-size state: no allocation.
#pragma once

#include <cstdint>

#include "flex/common/joint_params.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::node {

struct BoardConfigOptions {
  int joints = 7;
  TorqueLoopParams params[protocol::kMaxJoints] = {};  // each joint's set (ROBOT.yaml's)
  std::uint32_t answer_timeout_cycles = 100;  // 100 ms at 1 kHz: a board answers within a tick or two
  int retries = 2;
};

enum class ConfigFailure : std::uint8_t { kNone, kRefused, kSilent, kCrcMismatch };
const char* describe(ConfigFailure f);

struct ConfigResult {
  ConfigFailure failure = ConfigFailure::kNone;
  int joint = 0;                  // the joint that failed (1-based)
  std::uint8_t status = 0;        // kRefused: the board's AckStatus
  std::uint8_t param = 0;         // kRefused: the parameter of the refused frame (0: the commit)
  std::uint32_t expected_crc = 0, reported_crc = 0;  // kCrcMismatch
};

class BoardConfigurator {
 public:
  explicit BoardConfigurator(const BoardConfigOptions& options);
  // A frame the node received (a board info page or a parameter ack moves its joint on).
  void take(const protocol::NodeInbox::Message& m);
  // This cycle's requests: for every joint whose answer came (or is overdue), its next frame.
  // Returns how many were written into out (at most `max`).
  int requests(std::uint64_t cycle, protocol::CanFrame* out, int max);
  bool done() const;  // every joint configured
  bool failed() const { return result_.failure != ConfigFailure::kNone; }
  int awaiting() const;  // joints with a request in flight (a lockstep node waits for their answers)
  const ConfigResult& result() const { return result_; }

 private:
  enum class Step : std::uint8_t { kCounters, kStage, kCommit, kCrc, kDone };
  struct Joint {
    Step step = Step::kCounters;
    int field = 0;                // kStage: the index in kTorqueLoopFields
    bool waiting = false;         // a request in flight
    std::uint64_t asked_at = 0;   // cycle
    int attempts = 0;
    std::uint8_t query = 0;       // the in-flight query's counter
    std::uint8_t param_counter = 0;
  };
  protocol::CanFrame request(int j);  // the frame of joint j's current step
  void fail(ConfigFailure f, int j, std::uint8_t status = 0, std::uint8_t param = 0);
  void advance(int j);

  BoardConfigOptions options_;
  Joint joints_[protocol::kMaxJoints];
  std::uint32_t expected_crc_[protocol::kMaxJoints] = {};
  std::uint8_t query_counter_ = 0;
  ConfigResult result_;
};

}  // namespace flex::node
