#include "flex/node/board_configurator.hpp"

#include <bit>

#include "flex/common/joint_params_record.hpp"

namespace flex::node {

namespace {

using protocol::AckStatus;
using protocol::InfoPage;
using protocol::ParamOp;

std::uint32_t binary32_bits(double v) { return std::bit_cast<std::uint32_t>(static_cast<float>(v)); }

}  // namespace

const char* describe(ConfigFailure f) {
  switch (f) {
    case ConfigFailure::kNone: return "none";
    case ConfigFailure::kRefused: return "the board refused its configuration";
    case ConfigFailure::kSilent: return "the board did not answer its configuration";
    case ConfigFailure::kCrcMismatch: return "the board's configuration CRC is not the robot's";
  }
  return "unknown";
}

BoardConfigurator::BoardConfigurator(const BoardConfigOptions& options) : options_(options) {
  for (int j = 0; j < options_.joints; ++j) expected_crc_[j] = params_record_crc(as_binary32(options_.params[j]));
}

bool BoardConfigurator::done() const {
  for (int j = 0; j < options_.joints; ++j) {
    if (joints_[j].step != Step::kDone) return false;
  }
  return true;
}

int BoardConfigurator::awaiting() const {
  int n = 0;
  for (int j = 0; j < options_.joints; ++j) n += joints_[j].waiting ? 1 : 0;
  return n;
}

void BoardConfigurator::fail(ConfigFailure f, int j, std::uint8_t status, std::uint8_t param) {
  if (failed()) return;
  result_.failure = f;
  result_.joint = j + 1;
  result_.status = status;
  result_.param = param;
}

protocol::CanFrame BoardConfigurator::request(int j) {
  Joint& s = joints_[j];
  const auto target = static_cast<std::uint8_t>(j + 1);
  switch (s.step) {
    case Step::kCounters:
    case Step::kCrc: {
      s.query = query_counter_++;
      const InfoPage page = s.step == Step::kCounters ? InfoPage::kStreamCounters : InfoPage::kConfigCrc;
      return protocol::encode_board_query({target, static_cast<std::uint8_t>(page), s.query});
    }
    case Step::kStage: {
      const TorqueLoopFieldInfo& f = kTorqueLoopFields[s.field];
      return protocol::encode_param_write(
          {static_cast<std::uint8_t>(f.field), ParamOp::kStage, binary32_bits(options_.params[j].*(f.member)), s.param_counter++}, j + 1);
    }
    case Step::kCommit:
    case Step::kDone:
      break;
  }
  return protocol::encode_param_write({0, ParamOp::kCommit, 0, s.param_counter++}, j + 1);
}

void BoardConfigurator::take(const protocol::NodeInbox::Message& m) {
  using Kind = protocol::NodeInbox::Kind;
  const int j = m.joint - 1;
  if (j < 0 || j >= options_.joints || failed()) return;
  Joint& s = joints_[j];
  if (!s.waiting) return;
  if (m.kind == Kind::kBoardInfo && (s.step == Step::kCounters || s.step == Step::kCrc)) {
    const InfoPage page = s.step == Step::kCounters ? InfoPage::kStreamCounters : InfoPage::kConfigCrc;
    if (m.info.counter != s.query || m.info.page != static_cast<std::uint8_t>(page)) return;
    if (!m.info.known) return fail(ConfigFailure::kSilent, j);  // a board without the page: not this protocol
    if (s.step == Step::kCounters) {
      s.param_counter = protocol::next_param_counter(m.info.value);
    } else if (m.info.value != expected_crc_[j]) {
      result_.expected_crc = expected_crc_[j];
      result_.reported_crc = m.info.value;
      return fail(ConfigFailure::kCrcMismatch, j);
    }
    advance(j);
  } else if (m.kind == Kind::kParamAck && (s.step == Step::kStage || s.step == Step::kCommit)) {
    const bool commit = s.step == Step::kCommit;
    const auto param = commit ? std::uint8_t{0} : static_cast<std::uint8_t>(kTorqueLoopFields[s.field].field);
    if (m.ack.param != param || m.ack.op != (commit ? ParamOp::kCommit : ParamOp::kStage)) return;
    const auto want = static_cast<std::uint8_t>(commit ? AckStatus::kApplied : AckStatus::kStaged);
    if (m.ack.status != want) return fail(ConfigFailure::kRefused, j, m.ack.status, param);
    advance(j);
  }
}

void BoardConfigurator::advance(int j) {
  Joint& s = joints_[j];
  s.waiting = false;
  s.attempts = 0;
  switch (s.step) {
    case Step::kCounters: s.step = Step::kStage; s.field = 0; break;
    case Step::kStage:
      if (++s.field >= kTorqueLoopFieldCount) s.step = Step::kCommit;
      break;
    case Step::kCommit: s.step = Step::kCrc; break;
    case Step::kCrc: s.step = Step::kDone; break;
    case Step::kDone: break;
  }
}

int BoardConfigurator::requests(std::uint64_t cycle, protocol::CanFrame* out, int max) {
  int n = 0;
  for (int j = 0; j < options_.joints && !failed(); ++j) {
    Joint& s = joints_[j];
    if (s.step == Step::kDone) continue;
    if (s.waiting) {
      if (cycle - s.asked_at < options_.answer_timeout_cycles) continue;
      // Overdue: asked again (a stage or a query repeats harmlessly; a commit repeated after a
      // lost ack finds nothing staged and is refused: the board is asked for its CRC instead).
      if (++s.attempts > options_.retries) {
        fail(ConfigFailure::kSilent, j);
        break;
      }
      if (s.step == Step::kCommit) s.step = Step::kCrc;
    }
    if (n >= max) break;
    out[n++] = request(j);
    s.waiting = true;
    s.asked_at = cycle;
  }
  return n;
}

}  // namespace flex::node
