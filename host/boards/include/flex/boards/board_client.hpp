// The node's side of board management (protocol 1.3) over a BoardLink: list the boards on a bus
// with their identity, read a board's pages and parameters, write a parameter set (staged field
// by field, committed whole: the board validates and applies it, or refuses it by rule) and save
// it into the board's flash. What `flexctl boards`, `flexctl params` and the node's start-up use.
//
// A board answers queries and takes parameters only while it is not enabled; a request to an
// enabled board is refused here by name (its state frames say so). A client continues the board's
// parameter stream where the stream counters page says it stands, so that a second run is not
// refused as a replay.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "flex/boards/board_link.hpp"
#include "flex/common/joint_params.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::boards {

// A board that did not answer, refused a request, or answered what it should not: the message
// names the joint and why.
class BoardError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BoardIdentityReport {
  int joint = 0;
  std::uint32_t hardware = 0, firmware_version = 0, build_id = 0, bootloader_version = 0, config_crc = 0;
  std::array<std::uint32_t, 3> unique_id{};  // least significant word first
};

struct BootloaderReport {
  int joint = 0;
  protocol::BootStatusMsg status;  // its phase, detail and the bytes of an update it holds
};

struct BoardList {
  std::vector<BoardIdentityReport> boards;  // by joint
  std::vector<int> enabled;                 // joints seen enabled (they do not answer): not in boards
  // Joints that did not answer the query but whose bootloader did (an update under way or failed:
  // it can be flashed again).
  std::vector<BootloaderReport> in_bootloader;
};

struct BoardClientOptions {
  bool fd = true;                 // the bus's cyclic frames (the state frames this client watches)
  double answer_timeout_s = 0.2;  // a board answers within a tick or two; a loaded bus and a slow host
  int retries = 2;                // a query asked again when its answer did not come
  // A save: a page erase (22 ms typical, 24.5 ms at most: DS12288) and the record's double
  // words, one flash operation per board tick.
  double save_timeout_s = 2.0;
};

using ParamValues = std::vector<std::pair<TorqueLoopField, double>>;

class BoardClient {
 public:
  explicit BoardClient(BoardLink& link, BoardClientOptions options = {});

  // Every board that answers a broadcast query, each page of its identity; the joints up to
  // kMaxJoints that did not, asked whether their bootloader runs.
  BoardList list();
  // The joints' bootloaders asked where they stand (BootOp::kStatus, all at once): the answers from
  // a bootloader, by joint (an application's answer, phase kApplication, is not one).
  std::vector<BootloaderReport> bootloaders(const std::vector<int>& joints);
  // One page of one board. Throws BoardError when it does not answer or does not have the page.
  std::uint32_t read_page(int joint, std::uint8_t page);
  BoardIdentityReport identity(int joint);
  TorqueLoopParams read_params(int joint);  // the active set (binary32 on the wire)
  // Stages each value and commits the set; throws BoardError naming the refusal (the staged set
  // is aborted then: nothing changes).
  void write_params(int joint, const ParamValues& values);
  void save(int joint);  // the active set into the board's flash

  // The state the joint last reported (state frame or heartbeat) to this client, if any.
  std::optional<protocol::JointState> seen_state(int joint) const;

 private:
  struct Answer {
    int joint = 0;
    protocol::BoardInfoMsg info;
  };
  struct Ack {
    int joint = 0;
    protocol::ParamAckMsg ack;
  };
  // Receives until `done` holds or until_s; every frame decoded, states noted, answers and acks kept.
  template <typename Done>
  void pump(double until_s, Done&& done);
  void take(const protocol::CanFrame& f);
  std::optional<std::uint32_t> ask(int joint, std::uint8_t page);  // one query, its answer
  BoardError silent(int joint, const std::string& what) const;
  std::uint8_t next_param_counter(int joint);
  protocol::ParamAckMsg request(int joint, const protocol::ParamWriteMsg& m, double timeout_s);

  BoardLink& link_;
  BoardClientOptions options_;
  protocol::NodeInbox inbox_;
  std::vector<Answer> answers_;
  std::vector<Ack> acks_;
  std::vector<BootloaderReport> boot_answers_;
  std::optional<protocol::JointState> state_[protocol::kMaxJoints];
  std::uint8_t query_counter_ = 0;
};

// An ack's status as a sentence (a refusal by its rule: describe(ParamStatus)).
std::string ack_text(std::uint8_t status);

// The identity pages in the order list() asks for them.
inline constexpr protocol::InfoPage kIdentityPages[] = {
    protocol::InfoPage::kHardware,  protocol::InfoPage::kFirmwareVersion, protocol::InfoPage::kBuildId,
    protocol::InfoPage::kBootloaderVersion, protocol::InfoPage::kConfigCrc, protocol::InfoPage::kUniqueId0,
    protocol::InfoPage::kUniqueId1, protocol::InfoPage::kUniqueId2};

}  // namespace flex::boards
