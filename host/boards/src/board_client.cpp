#include "flex/boards/board_client.hpp"

#include <algorithm>
#include <bit>
#include <map>

namespace flex::boards {

namespace {

using protocol::AckStatus;
using protocol::InfoPage;
using protocol::JointState;
using protocol::ParamOp;

constexpr int kMaxFrames = 64;

std::uint8_t page_number(InfoPage p) { return static_cast<std::uint8_t>(p); }

void set_page(BoardIdentityReport& r, InfoPage page, std::uint32_t v) {
  switch (page) {
    case InfoPage::kHardware: r.hardware = v; break;
    case InfoPage::kFirmwareVersion: r.firmware_version = v; break;
    case InfoPage::kBuildId: r.build_id = v; break;
    case InfoPage::kBootloaderVersion: r.bootloader_version = v; break;
    case InfoPage::kConfigCrc: r.config_crc = v; break;
    case InfoPage::kUniqueId0: r.unique_id[0] = v; break;
    case InfoPage::kUniqueId1: r.unique_id[1] = v; break;
    case InfoPage::kUniqueId2: r.unique_id[2] = v; break;
    default: break;
  }
}

std::string joint_name(int joint) { return "joint " + std::to_string(joint); }

}  // namespace

std::string ack_text(std::uint8_t status) {
  const auto base = static_cast<std::uint8_t>(AckStatus::kInvalidBase);
  if (status >= base) return describe(static_cast<ParamStatus>(status - base));
  switch (static_cast<AckStatus>(status)) {
    case AckStatus::kStaged: return "staged";
    case AckStatus::kApplied: return "applied";
    case AckStatus::kAborted: return "aborted";
    case AckStatus::kUnknownParam: return "the board has no such parameter";
    case AckStatus::kNotWhileEnabled:
      return "refused: the joint is enabled, stopping or in fault (parameters change only while it is disabled)";
    case AckStatus::kNothingStaged: return "nothing staged to commit";
    case AckStatus::kSaved: return "saved";
    case AckStatus::kSaveFailed: return "the flash refused the save (the saved set before it stands)";
    case AckStatus::kNoStorage: return "this board keeps no configuration (nothing to save into)";
    case AckStatus::kInvalidBase: break;
  }
  return "unknown status " + std::to_string(status);
}

BoardClient::BoardClient(BoardLink& link, BoardClientOptions options)
    : link_(link), options_(options), inbox_(protocol::kMaxJoints, !options.fd, 2, 2) {}

void BoardClient::take(const protocol::CanFrame& f) {
  using Kind = protocol::NodeInbox::Kind;
  const protocol::NodeInbox::Message m = inbox_.receive(f);
  if (m.joint < 1 || m.joint > protocol::kMaxJoints) return;
  switch (m.kind) {
    case Kind::kState: state_[m.joint - 1] = m.state.state; break;
    case Kind::kJointHeartbeat: state_[m.joint - 1] = m.heartbeat.state; break;
    case Kind::kBoardInfo: answers_.push_back({m.joint, m.info}); break;
    case Kind::kParamAck: acks_.push_back({m.joint, m.ack}); break;
    case Kind::kBootStatus: boot_answers_.push_back({m.joint, m.boot}); break;
    default: break;
  }
}

template <typename Done>
void BoardClient::pump(double until_s, Done&& done) {
  protocol::CanFrame rx[kMaxFrames];
  while (!done()) {
    const double left = until_s - link_.now_s();
    if (left <= 0.0) return;
    const int n = link_.receive(rx, kMaxFrames, left);
    for (int i = 0; i < n; ++i) take(rx[i]);
  }
}

std::optional<protocol::JointState> BoardClient::seen_state(int joint) const {
  if (joint < 1 || joint > protocol::kMaxJoints) return std::nullopt;
  return state_[joint - 1];
}

BoardError BoardClient::silent(int joint, const std::string& what) const {
  if (seen_state(joint) == JointState::kEnabled) {
    return BoardError(joint_name(joint) + " is enabled: a board answers and takes parameters only while it is disabled");
  }
  return BoardError(joint_name(joint) + " did not answer " + what + " (no board with that joint number on the bus, or it is off)");
}

std::optional<std::uint32_t> BoardClient::ask(int joint, std::uint8_t page) {
  for (int attempt = 0; attempt <= options_.retries; ++attempt) {
    const std::uint8_t counter = query_counter_++;
    answers_.clear();
    if (!link_.send(protocol::encode_board_query({static_cast<std::uint8_t>(joint), page, counter}))) continue;
    const auto mine = [&] {
      return std::any_of(answers_.begin(), answers_.end(),
                         [&](const Answer& a) { return a.joint == joint && a.info.page == page && a.info.counter == counter; });
    };
    pump(link_.now_s() + options_.answer_timeout_s, mine);
    for (const Answer& a : answers_) {
      if (a.joint != joint || a.info.page != page || a.info.counter != counter) continue;
      if (!a.info.known) throw BoardError(joint_name(joint) + " has no page " + std::to_string(page));
      return a.info.value;
    }
  }
  return std::nullopt;
}

std::uint32_t BoardClient::read_page(int joint, std::uint8_t page) {
  if (joint < 1 || joint > protocol::kMaxJoints) {
    throw BoardError("joint " + std::to_string(joint) + ": joints are numbered 1 to " + std::to_string(protocol::kMaxJoints));
  }
  const std::optional<std::uint32_t> v = ask(joint, page);
  if (!v) throw silent(joint, "a query for page " + std::to_string(page));
  return *v;
}

BoardList BoardClient::list() {
  std::map<int, BoardIdentityReport> found;
  std::map<int, int> pages_of;  // answers per joint
  for (const InfoPage page : kIdentityPages) {
    const std::uint8_t p = page_number(page);
    const std::uint8_t counter = query_counter_++;
    answers_.clear();
    link_.send(protocol::encode_board_query({0, p, counter}));
    // The first page finds the boards (its whole timeout); the others end once each has answered.
    const std::size_t expected = found.size();
    const auto all = [&] {
      if (page == InfoPage::kHardware) return false;
      std::size_t n = 0;
      for (const Answer& a : answers_) n += a.info.page == p && a.info.counter == counter ? 1 : 0;
      return n >= expected;
    };
    pump(link_.now_s() + options_.answer_timeout_s, all);
    std::map<int, bool> answered;
    for (const Answer& a : answers_) {
      if (a.info.page != p || a.info.counter != counter || !a.info.known) continue;
      if (page != InfoPage::kHardware && found.count(a.joint) == 0) continue;  // came up meanwhile: not listed half
      found[a.joint].joint = a.joint;
      set_page(found[a.joint], page, a.info.value);
      answered[a.joint] = true;
    }
    for (auto& [joint, report] : found) {
      if (answered.count(joint) != 0) continue;
      // A lost answer: asked again, this board alone.
      const std::optional<std::uint32_t> v = ask(joint, p);
      if (!v) throw silent(joint, "the query for its identity page " + std::to_string(p));
      set_page(report, page, *v);
    }
  }
  BoardList out;
  for (const auto& [joint, report] : found) out.boards.push_back(report);
  std::vector<int> unlisted;
  for (int j = 1; j <= protocol::kMaxJoints; ++j) {
    if (found.count(j) != 0) continue;
    if (seen_state(j) == JointState::kEnabled) {
      out.enabled.push_back(j);
    } else {
      unlisted.push_back(j);
    }
  }
  if (!unlisted.empty()) out.in_bootloader = bootloaders(unlisted);
  return out;
}

std::vector<BootloaderReport> BoardClient::bootloaders(const std::vector<int>& joints) {
  const std::uint8_t counter = query_counter_++;
  boot_answers_.clear();
  for (const int j : joints) link_.send(protocol::encode_boot_command({protocol::BootOp::kStatus, 0, counter}, j));
  const auto all = [&] { return boot_answers_.size() >= joints.size(); };
  pump(link_.now_s() + options_.answer_timeout_s, all);
  std::map<int, BootloaderReport> by_joint;
  for (const BootloaderReport& r : boot_answers_) {
    const bool asked = std::find(joints.begin(), joints.end(), r.joint) != joints.end();
    if (asked && r.status.counter == counter && r.status.phase != protocol::BootPhase::kApplication) by_joint[r.joint] = r;
  }
  std::vector<BootloaderReport> out;
  for (const auto& [joint, r] : by_joint) out.push_back(r);
  return out;
}

BoardIdentityReport BoardClient::identity(int joint) {
  BoardIdentityReport r;
  r.joint = joint;
  for (const InfoPage page : kIdentityPages) set_page(r, page, read_page(joint, page_number(page)));
  return r;
}

TorqueLoopParams BoardClient::read_params(int joint) {
  TorqueLoopParams p;
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {
    const std::uint32_t bits = read_page(joint, static_cast<std::uint8_t>(page_number(InfoPage::kParamBase) + static_cast<int>(f.field)));
    p.*(f.member) = static_cast<double>(std::bit_cast<float>(bits));
  }
  return p;
}

// The counter after the last one the board accepted on its parameter stream (any, if none yet).
std::uint8_t BoardClient::next_param_counter(int joint) {
  return protocol::next_param_counter(read_page(joint, page_number(InfoPage::kStreamCounters)));
}

protocol::ParamAckMsg BoardClient::request(int joint, const protocol::ParamWriteMsg& m, double timeout_s) {
  acks_.clear();
  if (!link_.send(protocol::encode_param_write(m, joint))) throw BoardError(joint_name(joint) + ": the parameter frame could not be sent");
  const auto mine = [&] {
    return std::any_of(acks_.begin(), acks_.end(), [&](const Ack& a) { return a.joint == joint && a.ack.param == m.param && a.ack.op == m.op; });
  };
  pump(link_.now_s() + timeout_s, mine);
  for (const Ack& a : acks_) {
    if (a.joint == joint && a.ack.param == m.param && a.ack.op == m.op) return a.ack;
  }
  throw silent(joint, "a parameter frame");
}

void BoardClient::write_params(int joint, const ParamValues& values) {
  std::uint8_t counter = next_param_counter(joint);
  const auto abort_and_throw = [&](const std::string& why) {
    try {
      request(joint, {0, ParamOp::kAbort, 0, counter++}, options_.answer_timeout_s);
    } catch (const BoardError&) {
      // the refusal below is what the caller needs; a staged set is dropped by the next commit anyway
    }
    throw BoardError(joint_name(joint) + ": " + why);
  };
  for (const auto& [field, value] : values) {
    const TorqueLoopFieldInfo* info = field_info(field);
    if (info == nullptr) throw BoardError(joint_name(joint) + ": no such parameter");
    const auto bits = std::bit_cast<std::uint32_t>(static_cast<float>(value));
    const protocol::ParamAckMsg a = request(joint, {static_cast<std::uint8_t>(field), ParamOp::kStage, bits, counter++}, options_.answer_timeout_s);
    if (a.status != static_cast<std::uint8_t>(AckStatus::kStaged)) abort_and_throw(std::string(info->key) + ": " + ack_text(a.status));
  }
  const protocol::ParamAckMsg a = request(joint, {0, ParamOp::kCommit, 0, counter++}, options_.answer_timeout_s);
  if (a.status != static_cast<std::uint8_t>(AckStatus::kApplied)) throw BoardError(joint_name(joint) + " refused the set: " + ack_text(a.status));
}

void BoardClient::save(int joint) {
  const std::uint8_t counter = next_param_counter(joint);
  const protocol::ParamAckMsg a = request(joint, {protocol::kSaveParam, ParamOp::kCommit, protocol::kSaveValue, counter}, options_.save_timeout_s);
  if (a.status != static_cast<std::uint8_t>(AckStatus::kSaved)) throw BoardError(joint_name(joint) + " did not save: " + ack_text(a.status));
}

}  // namespace flex::boards
