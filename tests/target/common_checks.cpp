#include "common_checks.hpp"

#include <bit>
#include <cstdint>

#include "flex/common/det_math.hpp"
#include "flex/common/fixed.hpp"
#include "flex/protocol/codec.hpp"
#include "flex/protocol/crc.hpp"
#include "flex/protocol/frame_record.hpp"
#include "flex/protocol/joint_heartbeat.hpp"
#include "e2e_fault_model.hpp"

namespace flex::target_tests {

namespace {

Print g_print = nullptr;
int g_failed = 0, g_checks = 0;

void check(bool ok, const char* what, int line) {
  ++g_checks;
  if (ok) return;
  ++g_failed;
  char buf[16];
  int n = 0;
  for (int v = line, div = 10000; div > 0; div /= 10) {
    if (v / div != 0 || n > 0 || div == 1) buf[n++] = static_cast<char>('0' + (v / div) % 10);
  }
  buf[n] = '\0';
  g_print("FAIL line ");
  g_print(buf);
  g_print(": ");
  g_print(what);
  g_print("\n");
}

#define CHECK(expr) check((expr), #expr, __LINE__)

// Keeps inputs opaque to the optimizer, so the target computes at run time.
template <typename T>
T opaque(T v) {
  volatile T x = v;
  return x;
}

void crcs() {
  const char* text = "123456789";
  std::uint8_t bytes[9];
  for (int i = 0; i < 9; ++i) bytes[i] = opaque(static_cast<std::uint8_t>(text[i]));
  protocol::Crc32P4 c32;
  c32.add(bytes, 9);
  protocol::Crc16Ccitt c16;
  c16.add(bytes, 9);
  protocol::Crc8J1850 c8;
  c8.add(bytes, 9);
  CHECK(c32.value() == 0x1697D06Au);  // CRC-32/AUTOSAR check value
  CHECK(c16.value() == 0x29B1u);      // CRC-16/CCITT-FALSE
  CHECK(c8.value() == 0x4Bu);         // CRC-8/SAE-J1850
}

void fixed_point() {
  using Q = fx::Q<10, 21>;
  const Q a = Q::from_double(opaque(1.5));
  CHECK(a.raw() == 3 << 20);
  const Q big = Q::from_double(opaque(1e9));  // beyond Q10.21: saturates, never wraps
  CHECK(big.raw() == 2147483647);
  CHECK((big + big).raw() == 2147483647);
  CHECK((-big - big).raw() == -2147483647 - 1);
  CHECK(Q::from_double(opaque(0.5 / (1 << 21))).raw() == 0);    // a tie rounds to even (0)
  CHECK(Q::from_double(opaque(1.5 / (1 << 21))).raw() == 2);    // and (2)
  const auto product = fx::mul_wide(Q::from_double(opaque(-2.25)), Q::from_double(opaque(4.0)));
  CHECK((fx::narrow<21>(product)).raw() == -9 * (1 << 21));
  CHECK(fx::narrow<6>(Q::from_double(opaque(3.0078125)).wide()).raw() == 192);  // 3.0078 -> 192/64 (tie to even)
}

void det_math() {
  // At run time on this machine the same bits as the compiler's constant evaluation (IEEE-754
  // double arithmetic, no contraction): what makes the boards' one-time conversions agree.
  constexpr double kAtCompileTime = det::sqrt(2.0);
  const double r = det::sqrt(opaque(2.0));
  CHECK(std::bit_cast<std::uint64_t>(r) == std::bit_cast<std::uint64_t>(kAtCompileTime));
  CHECK(r * r > 2.0 - 1e-15 && r * r < 2.0 + 1e-15);  // within a few ulps
  constexpr double kSin = det::sin(0.5);
  CHECK(std::bit_cast<std::uint64_t>(det::sin(opaque(0.5))) == std::bit_cast<std::uint64_t>(kSin));
  CHECK(det::sqrt(opaque(0.0)) == 0.0);
}

void protocol_round_trip() {
  protocol::CommandMsg cmd;
  cmd.counter = opaque(static_cast<std::uint8_t>(5));
  for (int j = 0; j < protocol::kMaxJoints; ++j) cmd.u[j] = protocol::TorqueWire::from_double(opaque(-10.5 + 3.25 * j));
  const protocol::CanFrame f = protocol::encode_command(cmd);
  CHECK(f.id == 0x020 && f.len == 20 && f.fd);
  protocol::CommandMsg back;
  CHECK(protocol::decode_command(f, back) == protocol::DecodeStatus::kOk);
  bool same = back.counter == cmd.counter;
  for (int j = 0; j < protocol::kMaxJoints; ++j) same = same && back.u[j] == cmd.u[j];
  CHECK(same);
  protocol::CanFrame bad = f;
  bad.data[3] = static_cast<std::uint8_t>(bad.data[3] ^ 0x10u);
  CHECK(protocol::decode_command(bad, back) == protocol::DecodeStatus::kBadCrc);
  bad = f;
  bad.len = 16;
  CHECK(protocol::decode_command(bad, back) == protocol::DecodeStatus::kWrongLength);

  // A joint's inbox: accepted once, a repeated counter rejected and counted, nothing applied.
  protocol::JointInbox inbox(3, false);
  CHECK(inbox.receive(f).kind == protocol::JointInbox::Kind::kCommand);
  CHECK(inbox.receive(f).kind == protocol::JointInbox::Kind::kNone);
  CHECK(inbox.counts().accepted == 1 && inbox.counts().total_rejected() == 1);

  protocol::StateMsg s;
  s.theta = protocol::ThetaWire::from_double(opaque(-1.25));
  s.theta_dot = protocol::ThetaDotWire::from_double(opaque(0.75));
  s.tau = protocol::TorqueWire::from_double(opaque(42.0));
  s.state = protocol::JointState::kEnabled;
  s.counter = 200;
  const protocol::CanFrame sf = protocol::encode_state(s, 6);
  protocol::StateMsg sb;
  CHECK(protocol::decode_state(sf, 6, sb) == protocol::DecodeStatus::kOk);
  CHECK(sb.theta == s.theta && sb.theta_dot == s.theta_dot && sb.tau == s.tau && sb.state == s.state);
  CHECK(protocol::decode_state(sf, 5, sb) != protocol::DecodeStatus::kOk);  // another joint's id

  std::uint8_t record[protocol::kMaxFrameRecordBytes];
  const int n = protocol::encode_frame_record(sf, record);
  protocol::CanFrame r;
  CHECK(n == 16 && protocol::decode_frame_record_header(record, r) && r.id == sf.id && r.len == sf.len && r.fd);
  record[1] = 0x08;  // identifier beyond 11 bits
  CHECK(!protocol::decode_frame_record_header(record, r));

  // The joint heartbeat's dropped-frame count: carried, and saturated past its 16 bits.
  protocol::HeartbeatMsg hb;
  hb.counter = 7;
  protocol::JointHealth health;
  protocol::HeartbeatMsg hb_back;
  const protocol::CanFrame hf = protocol::encode_joint_heartbeat(hb, {opaque(static_cast<std::uint32_t>(1234))}, 4);
  CHECK(hf.len == 8 && !hf.fd);
  CHECK(protocol::decode_joint_heartbeat(hf, 4, hb_back, health) == protocol::DecodeStatus::kOk);
  CHECK(health.frames_dropped == 1234 && hb_back.counter == 7);
  const protocol::CanFrame full = protocol::encode_joint_heartbeat(hb, {opaque(static_cast<std::uint32_t>(70000))}, 4);
  CHECK(protocol::decode_joint_heartbeat(full, 4, hb_back, health) == protocol::DecodeStatus::kOk);
  CHECK(health.frames_dropped == 65535);
}

// The E2E receiver's fault model (tests/support/e2e_fault_model.hpp): per alive counter, and the
// command stream through a board's inbox (delivered exactly when accepted).
void e2e_fault_model() {
  for (const auto& c : e2e_cases::kCases) {
    protocol::AliveCounter a(opaque(c.bits), 2, 2);
    const bool classic = c.bits == 4;
    protocol::JointInbox inbox(3, classic);
    for (int k = 0; k < c.steps; ++k) {
      const bool ok = a.check(opaque(c.step[k].counter)) == c.step[k].expected;
      check(ok, c.fault, __LINE__);
      protocol::CommandMsg m;
      m.counter = c.step[k].counter;
      const protocol::CanFrame f = classic ? protocol::encode_command_part(m, 1) : protocol::encode_command(m);
      const bool delivered = inbox.receive(f).kind == protocol::JointInbox::Kind::kCommand;
      check(delivered == (c.step[k].expected == protocol::DecodeStatus::kOk), c.fault, __LINE__);
    }
  }
}

}  // namespace

int run_common_checks(Print print) {
  g_print = print;
  g_failed = g_checks = 0;
  crcs();
  fixed_point();
  det_math();
  protocol_round_trip();
  e2e_fault_model();
  return g_failed;
}

}  // namespace flex::target_tests
