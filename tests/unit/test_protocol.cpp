// The CAN protocol: CRC check values, every frame's round trip, and every way decoding refuses.
#include <catch2/catch.hpp>
#include <cstring>

#include "flex/protocol/codec.hpp"
#include "flex/protocol/crc.hpp"
#include "flex/protocol/joint_heartbeat.hpp"

using namespace flex::protocol;

namespace {

const std::uint8_t kCheck[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};

CommandMsg sample_command() {
  CommandMsg m;
  m.counter = 41;
  m.mode = Mode::kTorque;
  for (int j = 0; j < kMaxJoints; ++j) m.u[j] = TorqueWire::from_raw(1000 * (j + 1) * (j % 2 ? -1 : 1));
  m.u[6] = TorqueWire::from_raw(-32768);  // the format's extreme
  return m;
}

StateMsg sample_state() {
  StateMsg s;
  s.theta = ThetaWire::from_raw(-1234567);
  s.theta_dot = ThetaDotWire::from_raw(8388607);
  s.tau = TorqueWire::from_raw(-17);
  s.state = JointState::kEnabled;
  s.fault = FaultCode::kNone;
  s.counter = 200;
  return s;
}

}  // namespace

TEST_CASE("protocol: CRC check values of the three end-to-end CRCs", "[protocol]") {
  Crc32P4 c32;
  c32.add(kCheck, sizeof kCheck);
  CHECK(c32.value() == 0x1697D06Au);  // AUTOSAR CRC32P4
  Crc16Ccitt c16;
  c16.add(kCheck, sizeof kCheck);
  CHECK(c16.value() == 0x29B1u);  // CRC-16/CCITT-FALSE
  Crc8J1850 c8;
  c8.add(kCheck, sizeof kCheck);
  CHECK(c8.value() == 0x4Bu);  // CRC-8/SAE-J1850
}

namespace {

// The Rocksoft model, bit by bit, from nothing but a CrcParameters (what the DBC states).
std::uint32_t bitwise_crc(const CrcParameters& p, const std::uint8_t* data, std::size_t n) {
  const auto reflect = [](std::uint32_t v, int bits) {
    std::uint32_t r = 0;
    for (int i = 0; i < bits; ++i) r |= ((v >> i) & 1u) << (bits - 1 - i);
    return r;
  };
  const std::uint64_t top = 1ull << (p.width - 1), mask = (top << 1) - 1;
  std::uint64_t reg = p.init;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t byte = p.reflected ? reflect(data[i], 8) : data[i];
    reg ^= static_cast<std::uint64_t>(byte) << (p.width - 8);
    for (int k = 0; k < 8; ++k) reg = ((reg & top) ? (reg << 1) ^ p.poly : reg << 1) & mask;
  }
  if (p.reflected) reg = reflect(static_cast<std::uint32_t>(reg), p.width);
  return static_cast<std::uint32_t>((reg ^ p.xor_out) & mask);
}

template <typename Crc>
std::uint32_t table_crc(const std::uint8_t* data, std::size_t n) {
  Crc c;
  c.add(data, n);
  return c.value();
}

}  // namespace

TEST_CASE("protocol: the stated CRC parameters (the DBC's comments) compute what the CRCs compute", "[protocol]") {
  std::uint8_t data[70];
  std::uint32_t x = 12345;
  for (auto& b : data) b = static_cast<std::uint8_t>((x = x * 1103515245u + 12345u) >> 24);
  for (const CrcKind k : {CrcKind::kCrc8J1850, CrcKind::kCrc16Ccitt, CrcKind::kCrc32P4}) {
    const CrcParameters p = crc_parameters(k);
    INFO(p.name);
    CHECK(p.width == 8 * crc_bytes(k));
    CHECK(bitwise_crc(p, kCheck, sizeof kCheck) == p.check);
    for (std::size_t n = 0; n <= sizeof data; ++n) {
      const std::uint32_t table = k == CrcKind::kCrc8J1850    ? table_crc<Crc8J1850>(data, n)
                                  : k == CrcKind::kCrc16Ccitt ? table_crc<Crc16Ccitt>(data, n)
                                                              : table_crc<Crc32P4>(data, n);
      CHECK(bitwise_crc(p, data, n) == table);
    }
  }
}

TEST_CASE("protocol: every layout fits its frame, signals do not overlap, the CRC is last or inside", "[protocol]") {
  for (const Layout* l : kAllLayouts) {
    INFO(l->name);
    CHECK(valid_length(l->fd, l->length));
    CHECK((l->fd || l->length <= 8));
    bool used[8 * kMaxPayload] = {};
    for (int k = 0; k < 8 * crc_bytes(l->crc); ++k) used[8 * l->crc_byte + k] = true;
    CHECK(l->crc_byte + crc_bytes(l->crc) <= l->length);
    for (int i = 0; i < l->signal_count; ++i) {
      const Signal& s = l->signals[i];
      INFO(s.name);
      CHECK(s.start_bit + s.length <= 8 * l->length);
      for (int b = s.start_bit; b < s.start_bit + s.length; ++b) {
        CHECK_FALSE(used[b]);
        used[b] = true;
      }
    }
    CHECK(l->counter < l->signal_count);
  }
}

TEST_CASE("protocol: identifiers are unique over every instance", "[protocol]") {
  bool seen[2048] = {};
  for (const Layout* l : kAllLayouts) {
    for (int j = 1; j <= instances(*l, kMaxJoints); ++j) {
      const std::uint32_t id = frame_id(*l, j);
      INFO(l->name << " " << j << " id " << id);
      REQUIRE(id < 2048);
      CHECK_FALSE(seen[id]);
      seen[id] = true;
      int joint = -1;
      CHECK(layout_for_id(id, joint) == l);
      CHECK(joint == (l->per_joint ? j : 0));
    }
  }
}

TEST_CASE("protocol: command and state round-trip bit for bit, FD and classic", "[protocol]") {
  const CommandMsg c = sample_command();
  const CanFrame f = encode_command(c);
  CHECK(f.id == 0x020);
  CHECK(f.len == 20);
  CHECK(f.fd);
  CommandMsg back;
  REQUIRE(decode_command(f, back) == DecodeStatus::kOk);
  CHECK(back.counter == c.counter);
  CHECK(back.mode == c.mode);
  for (int j = 0; j < kMaxJoints; ++j) CHECK(back.u[j].raw() == c.u[j].raw());
  CommandMsg parts;
  for (int g = 1; g <= 3; ++g) REQUIRE(decode_command_part(encode_command_part(c, g), g, parts) == DecodeStatus::kOk);
  for (int j = 0; j < kMaxJoints; ++j) CHECK(parts.u[j].raw() == c.u[j].raw());
  CHECK(parts.counter == (c.counter & 0x0F));

  const StateMsg s = sample_state();
  StateMsg sb;
  REQUIRE(decode_state(encode_state(s, 3), 3, sb) == DecodeStatus::kOk);
  CHECK(sb.theta.raw() == s.theta.raw());
  CHECK(sb.theta_dot.raw() == s.theta_dot.raw());
  CHECK(sb.tau.raw() == s.tau.raw());
  CHECK(sb.state == s.state);
  CHECK(sb.counter == s.counter);
  StateMsg halves;
  REQUIRE(decode_state_a(encode_state_a(s, 3), 3, halves) == DecodeStatus::kOk);
  REQUIRE(decode_state_b(encode_state_b(s, 3), 3, halves) == DecodeStatus::kOk);
  CHECK(halves.theta.raw() == s.theta.raw());
  CHECK(halves.tau.raw() == s.tau.raw());
  // Wider than the wire: saturates, never wraps.
  StateMsg wide = s;
  wide.theta = ThetaWire::from_raw(100000000);
  REQUIRE(decode_state(encode_state(wide, 1), 1, sb) == DecodeStatus::kOk);
  CHECK(sb.theta.raw() == 8388607);
}

TEST_CASE("protocol: the sporadic frames round-trip", "[protocol]") {
  ControlMsg c{4, ControlCommand::kReset, 9}, cb;
  REQUIRE(decode_control(encode_control(c), cb) == DecodeStatus::kOk);
  CHECK((cb.target == 4 && cb.command == ControlCommand::kReset && cb.counter == 9));
  EmergencyMsg e{FaultCode::kCommandTimeout, JointState::kFault, 3}, eb;
  REQUIRE(decode_emergency(encode_emergency(e, 2), 2, eb) == DecodeStatus::kOk);
  CHECK(eb.fault == FaultCode::kCommandTimeout);
  const float value = 0.448f;
  std::uint32_t bits;
  std::memcpy(&bits, &value, 4);
  ParamWriteMsg p{3, ParamOp::kStage, bits, 17}, pb;
  REQUIRE(decode_param_write(encode_param_write(p, 5), 5, pb) == DecodeStatus::kOk);
  CHECK((pb.param == 3 && pb.op == ParamOp::kStage && pb.value_bits == bits && pb.counter == 17));
  ParamAckMsg a{3, ParamOp::kCommit, static_cast<std::uint8_t>(AckStatus::kApplied), 1}, ab;
  REQUIRE(decode_param_ack(encode_param_ack(a, 5), 5, ab) == DecodeStatus::kOk);
  CHECK(ab.status == static_cast<std::uint8_t>(AckStatus::kApplied));
  HeartbeatMsg h, hb;
  h.state = JointState::kReady;
  h.counter = 77;
  REQUIRE(decode_joint_heartbeat(encode_joint_heartbeat(h, 7), 7, hb) == DecodeStatus::kOk);
  CHECK((hb.version_major == kVersionMajor && hb.state == JointState::kReady && hb.counter == 77));
  REQUIRE(decode_node_heartbeat(encode_node_heartbeat(h), hb) == DecodeStatus::kOk);
}

TEST_CASE("protocol: the joint heartbeat carries the board's dropped frames, saturated at 65535, in a classic frame",
          "[protocol]") {
  CHECK(kJointHeartbeatLayout.length == 8);  // still a classic CAN frame
  CHECK_FALSE(kJointHeartbeatLayout.fd);
  CHECK(kMaxFramesDropped == 65535);
  HeartbeatMsg h;
  h.state = JointState::kSafeStop;
  h.fault = FaultCode::kNodeRequest;
  h.counter = 201;
  // A count of 0: the bytes of the codec's encoder, which carries none.
  const CanFrame plain = encode_joint_heartbeat(h, 3);
  const CanFrame zero = encode_joint_heartbeat(h, JointHealth{0}, 3);
  REQUIRE(plain.len == 8);
  CHECK((zero.id == plain.id && zero.len == plain.len && zero.fd == plain.fd));
  CHECK(std::memcmp(zero.data, plain.data, plain.len) == 0);
  for (const std::uint32_t n : {1u, 4660u, 65534u, 65535u}) {
    INFO("frames dropped " << n);
    HeartbeatMsg hb;
    JointHealth health;
    REQUIRE(decode_joint_heartbeat(encode_joint_heartbeat(h, JointHealth{n}, 3), 3, hb, health) == DecodeStatus::kOk);
    CHECK(health.frames_dropped == n);
    CHECK((hb.state == JointState::kSafeStop && hb.fault == FaultCode::kNodeRequest && hb.counter == 201));
    CHECK(hb.version_major == kVersionMajor);
  }
  // Past the signal's width: the maximum, never a wrap to a small count.
  for (const std::uint32_t n : {65536u, 65537u, 131072u, 4294967295u}) {
    INFO("frames dropped " << n);
    HeartbeatMsg hb;
    JointHealth health;
    REQUIRE(decode_joint_heartbeat(encode_joint_heartbeat(h, JointHealth{n}, 3), 3, hb, health) == DecodeStatus::kOk);
    CHECK(health.frames_dropped == 65535);
  }
  // A refused frame leaves both untouched; the codec's decoder reads the same frame, count aside.
  CanFrame bad = encode_joint_heartbeat(h, JointHealth{7}, 3);
  HeartbeatMsg plain_decoded;
  REQUIRE(decode_joint_heartbeat(bad, 3, plain_decoded) == DecodeStatus::kOk);
  CHECK(plain_decoded.counter == 201);
  bad.data[4] = static_cast<std::uint8_t>(bad.data[4] ^ 1u);
  HeartbeatMsg untouched;
  untouched.counter = 9;
  JointHealth kept{123};
  CHECK(decode_joint_heartbeat(bad, 3, untouched, kept) == DecodeStatus::kBadCrc);
  CHECK(untouched.counter == 9);
  CHECK(kept.frames_dropped == 123);
  // The old 6-byte heartbeat is refused by its length.
  CanFrame short_frame = encode_joint_heartbeat(h, 3);
  short_frame.len = 6;
  CHECK(decode_joint_heartbeat(short_frame, 3, untouched, kept) == DecodeStatus::kWrongLength);
}

TEST_CASE("protocol: the boot data frames round-trip, FD and classic, and every single-bit error fails the CRC", "[protocol]") {
  BootDataMsg d, db;
  d.offset = 0xABCDE8;
  d.counter = 5;
  for (int i = 0; i < kBootDataBytes; ++i) d.data[i] = static_cast<std::uint8_t>(i * 37 + 1);
  const CanFrame fd = encode_boot_data(d);
  CHECK((fd.id == 0x6E0 && fd.len == 64 && fd.fd));
  REQUIRE(decode_boot_data(fd, db) == DecodeStatus::kOk);
  CHECK((db.offset == d.offset && db.counter == 5 && std::memcmp(db.data, d.data, kBootDataBytes) == 0));
  BootDataClassicMsg c, cb;
  c.index = 65535;
  for (int i = 0; i < kBootDataClassicBytes; ++i) c.data[i] = static_cast<std::uint8_t>(0xF0 + i);
  const CanFrame classic = encode_boot_data_classic(c);
  CHECK((classic.id == 0x6E1 && classic.len == 8 && !classic.fd));
  REQUIRE(decode_boot_data_classic(classic, cb) == DecodeStatus::kOk);
  CHECK((cb.index == 65535 && std::memcmp(cb.data, c.data, kBootDataClassicBytes) == 0));
  for (const CanFrame& good : {fd, classic}) {
    for (int b = 0; b < 8 * good.len; ++b) {
      CanFrame f = good;
      f.data[b / 8] = static_cast<std::uint8_t>(f.data[b / 8] ^ (1u << (b % 8)));
      INFO("frame " << good.id << ", bit " << b);
      CHECK((good.fd ? decode_boot_data(f, db) : decode_boot_data_classic(f, cb)) != DecodeStatus::kOk);
    }
  }
  CHECK(decode_boot_data_classic(fd, cb) == DecodeStatus::kUnknownId);
}

TEST_CASE("protocol: decoding refuses and changes nothing", "[protocol]") {
  const CommandMsg c = sample_command();
  const CanFrame good = encode_command(c);
  CommandMsg untouched;
  untouched.counter = 123;
  const auto refused = [&](const CanFrame& f, DecodeStatus expected) {
    CommandMsg m = untouched;
    CHECK(decode_command(f, m) == expected);
    CHECK(m.counter == 123);
    CHECK(m.u[0].raw() == 0);
  };
  SECTION("every single-bit error in the payload fails the CRC") {
    for (int b = 0; b < 8 * good.len; ++b) {
      CanFrame f = good;
      f.data[b / 8] = static_cast<std::uint8_t>(f.data[b / 8] ^ (1u << (b % 8)));
      INFO("bit " << b);
      CommandMsg m = untouched;
      const DecodeStatus s = decode_command(f, m);
      CHECK(s != DecodeStatus::kOk);
      CHECK(m.counter == 123);
    }
  }
  SECTION("wrong length, classic format, wrong identifier") {
    CanFrame f = good;
    f.len = 24;
    refused(f, DecodeStatus::kWrongLength);
    f = good;
    f.fd = false;
    refused(f, DecodeStatus::kWrongLength);
    f = good;
    f.id = 0x021;
    refused(f, DecodeStatus::kUnknownId);
  }
  SECTION("the same bytes under another identifier fail the CRC (the data ID is in it)") {
    StateMsg s = sample_state();
    CanFrame f = encode_state(s, 2);
    f.id = frame_id(kStateLayout, 3);
    StateMsg m;
    CHECK(decode_state(f, 3, m) == DecodeStatus::kBadCrc);
  }
  SECTION("an unknown mode, even with a correct CRC") {
    CanFrame g = good;
    put_bits(g.data, 8, 8, 7);
    Crc32P4 crc;
    const std::uint8_t id[2] = {0x20, 0x00};
    crc.add(id, 2);
    crc.add(g.data, 16);
    const std::uint32_t v = crc.value();
    for (int k = 0; k < 4; ++k) g.data[16 + k] = static_cast<std::uint8_t>(v >> (8 * k));
    refused(g, DecodeStatus::kOutOfRange);
  }
  SECTION("stray bytes, and unused slots that are not zero, with a correct CRC") {
    // A 5-byte control frame sent as 8 with a stray byte: wrong length, not silently accepted.
    ControlMsg ctl{0, ControlCommand::kEnable, 1}, m;
    CanFrame g = encode_control(ctl);
    g.len = 8;
    g.data[6] = 1;
    CHECK(decode_control(g, m) == DecodeStatus::kWrongLength);
    // The classic command's third group has unused joint slots: they must be zero.
    CommandMsg cm = sample_command();
    CanFrame p = encode_command_part(cm, 3);
    put_bits(p.data, 24, 16, 5);  // u_b of group 3 (joint 8) set
    Crc8J1850 crc;
    const std::uint8_t id[2] = {0x23, 0x00};
    crc.add(id, 2);
    crc.add(p.data, 7);
    p.data[7] = crc.value();
    CommandMsg out;
    CHECK(decode_command_part(p, 3, out) == DecodeStatus::kOutOfRange);
  }
  SECTION("a non-finite parameter value") {
    ParamWriteMsg p{1, ParamOp::kStage, 0x7FC00000u, 1}, m;  // quiet NaN
    CHECK(decode_param_write(encode_param_write(p, 1), 1, m) == DecodeStatus::kNotFinite);
    p.value_bits = 0x7F800000u;  // +inf
    CHECK(decode_param_write(encode_param_write(p, 1), 1, m) == DecodeStatus::kNotFinite);
  }
}

TEST_CASE("protocol: alive counters refuse repeats, stale frames and jumps, a jump resynchronizes only after sync_frames in order",
          "[protocol]") {
  AliveCounter a(8, 2, 2);
  CHECK(a.check(250) == DecodeStatus::kOk);  // first: synchronizes
  CHECK(a.check(251) == DecodeStatus::kOk);
  CHECK(a.check(251) == DecodeStatus::kCounterRepeated);
  CHECK(a.check(254) == DecodeStatus::kOk);  // two lost: allowed
  CHECK(a.check(253) == DecodeStatus::kCounterStale);  // behind the last accepted
  CHECK(a.check(2) == DecodeStatus::kCounterSkipped);  // 255, 0, 1 lost: three
  CHECK(a.check(3) == DecodeStatus::kCounterResync);   // one in order after the jump: not yet
  CHECK(a.check(4) == DecodeStatus::kOk);              // the second: trusted again
  CHECK(a.check(5) == DecodeStatus::kOk);
  a.reset();
  CHECK(a.check(100) == DecodeStatus::kOk);  // after a reset the first frame synchronizes again
  AliveCounter c4(4, 0, 1);
  CHECK(c4.check(15) == DecodeStatus::kOk);
  CHECK(c4.check(0) == DecodeStatus::kOk);  // wraps at 16
  CHECK(c4.check(2) == DecodeStatus::kCounterSkipped);
  CHECK(c4.check(3) == DecodeStatus::kOk);  // sync_frames 1: the first in order after the jump
}

TEST_CASE("protocol: the inboxes accept what is theirs, count every refusal", "[protocol]") {
  JointInbox joint(3, false);
  CommandMsg c = sample_command();
  auto m = joint.receive(encode_command(c));
  REQUIRE(m.kind == JointInbox::Kind::kCommand);
  CHECK(m.command.u[2].raw() == c.u[2].raw());
  CHECK(joint.receive(encode_command(c)).kind == JointInbox::Kind::kNone);  // repeated counter
  CHECK(joint.counts().rejected[static_cast<int>(DecodeStatus::kCounterRepeated)] == 1);
  CHECK(joint.receive(encode_param_write({1, ParamOp::kStage, 0, 1}, 4)).kind == JointInbox::Kind::kNone);  // joint 4's
  CHECK(joint.counts().total_rejected() == 1);
  CHECK(joint.receive(encode_control({5, ControlCommand::kEnable, 1})).kind == JointInbox::Kind::kNone);  // joint 5's
  CHECK(joint.counts().total_rejected() == 1);  // checked on the control stream, not refused
  CHECK(joint.receive(encode_control({0, ControlCommand::kEnable, 2})).kind == JointInbox::Kind::kControl);  // everyone's

  JointInbox classic(7, true);
  c.counter = 5;
  CHECK(classic.receive(encode_command_part(c, 3)).kind == JointInbox::Kind::kCommand);
  CHECK(classic.receive(encode_command(c)).kind == JointInbox::Kind::kNone);  // the FD frame is not its format

  NodeInbox node(7, false);
  StateMsg s = sample_state();
  auto n = node.receive(encode_state(s, 6));
  REQUIRE(n.kind == NodeInbox::Kind::kState);
  CHECK(n.joint == 6);
  CanFrame unknown;
  unknown.id = 0x7FF;
  unknown.len = 1;
  CHECK(node.receive(unknown).kind == NodeInbox::Kind::kNone);
  CHECK(node.counts().rejected[static_cast<int>(DecodeStatus::kUnknownId)] == 1);

  NodeInbox classic_node(7, true);
  CHECK(classic_node.receive(encode_state_a(s, 2)).kind == NodeInbox::Kind::kNone);  // waits for B
  const auto both = classic_node.receive(encode_state_b(s, 2));
  REQUIRE(both.kind == NodeInbox::Kind::kState);
  CHECK(both.state.theta.raw() == s.theta.raw());
  CHECK(both.state.tau.raw() == s.tau.raw());
  StateMsg other = s;
  other.counter = static_cast<std::uint8_t>(s.counter + 1);
  classic_node.receive(encode_state_a(s, 2));
  CHECK(classic_node.receive(encode_state_b(other, 2)).kind == NodeInbox::Kind::kNone);  // halves of different cycles
}

#include "flex/protocol/bus_timing.hpp"

TEST_CASE("bus timing: worst-case stuffed frame lengths", "[protocol]") {
  // Classic, 11-bit identifier, 8 bytes: the textbook 135 bits (Davis, Burns, Bril, Lukkien 2007).
  CHECK(worst_case_frame_bits(false, false, 8).total() == 135);
  CHECK(worst_case_frame_bits(false, false, 0).total() == 55);
  // FD with BRS: 34 bits at the nominal rate whatever the payload.
  for (const int n : {0, 8, 12, 16, 20, 64}) CHECK(worst_case_frame_bits(true, true, n).nominal == 34);
  // The CRC grows from 17 to 21 bits (and one fixed stuff bit) past 16 data bytes.
  const int step16 = worst_case_frame_bits(true, true, 20).data - worst_case_frame_bits(true, true, 16).data;
  const int step12 = worst_case_frame_bits(true, true, 16).data - worst_case_frame_bits(true, true, 12).data;
  CHECK(step16 == step12 + 5);
  // Without BRS the data phase runs at the nominal rate: same bits, all nominal.
  CHECK(worst_case_frame_bits(true, false, 20).nominal == worst_case_frame_bits(true, true, 20).total());
  CHECK(worst_case_frame_bits(true, false, 20).data == 0);
}
