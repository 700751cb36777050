// The board's side of board management (protocol 1.3): the board query answered page by page
// (identity, configuration CRC, stream counters, the active parameters), only while not enabled;
// the save request (parameter 63, commit, "save") into the board's flash, its refusals, a power
// cut in the middle, and a board that boots from what it saved.
#include <bit>
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

#include "flex/common/joint_params_record.hpp"
#include "flex/common/version.hpp"
#include "flex/firmware/params_storage.hpp"
#include "flex/hal/sim/sim_flash.hpp"
#include "joint_bench.hpp"

using namespace joint_bench;

namespace {

fw::JointAppConfig identified() {
  fw::JointAppConfig c;
  c.identity.hardware = 3;
  c.identity.firmware_version = kProjectVersion;
  c.identity.build_id = 0xC0FFEE01u;
  c.identity.bootloader_version = 0x01020003u;
  c.identity.unique_id[0] = 0x11111111u;
  c.identity.unique_id[1] = 0x22222222u;
  c.identity.unique_id[2] = 0x33333333u;
  return c;
}

CanFrame query(std::uint8_t page, std::uint8_t target = 0, std::uint8_t counter = 7) { return encode_board_query({target, page, counter}); }

// The board info frames the board sent since `from`.
std::vector<BoardInfoMsg> infos(const Bench& b, std::size_t from = 0) {
  std::vector<BoardInfoMsg> out;
  for (std::size_t i = from; i < b.sent.size(); ++i) {
    BoardInfoMsg m;
    if (decode_board_info(b.sent[i], 2, m) == DecodeStatus::kOk) out.push_back(m);
  }
  return out;
}

BoardInfoMsg ask(Bench& b, std::uint8_t page) {
  const std::size_t from = b.sent.size();
  b.tick({query(page)});
  const auto got = infos(b, from);
  REQUIRE(got.size() == 1);
  CHECK(got[0].page == page);
  CHECK(got[0].counter == 7);  // the query's, echoed
  return got[0];
}

CanFrame save_frame(Bench& b, std::uint32_t value = kSaveValue) {
  return encode_param_write({kSaveParam, ParamOp::kCommit, value, b.param_counter++}, 2);
}

std::uint8_t page_of(TorqueLoopField f) { return static_cast<std::uint8_t>(static_cast<int>(InfoPage::kParamBase) + static_cast<int>(f)); }

// Ticks until the board's last ack is not older than `from` (a save takes one flash operation a tick).
ParamAckMsg ack_after(Bench& b, std::size_t from, int max_ticks = 100) {
  for (int k = 0; k < max_ticks; ++k) {
    for (std::size_t i = from; i < b.sent.size(); ++i) {
      ParamAckMsg a;
      if (decode_param_ack(b.sent[i], 2, a) == DecodeStatus::kOk) return a;
    }
    b.tick();
  }
  FAIL("no ack within " << max_ticks << " ticks");
  return {};
}

}  // namespace

TEST_CASE("board info: every identity page as configured, the configuration CRC of the active set", "[board-info]") {
  Bench b(2, false, identified());
  b.tick({b.heartbeat()});
  const fw::BoardIdentity& id = identified().identity;
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kHardware)).value == id.hardware);
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kFirmwareVersion)).value == id.firmware_version);
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kBuildId)).value == id.build_id);
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kBootloaderVersion)).value == id.bootloader_version);
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kUniqueId0)).value == id.unique_id[0]);
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kUniqueId1)).value == id.unique_id[1]);
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kUniqueId2)).value == id.unique_id[2]);
  const BoardInfoMsg crc = ask(b, static_cast<std::uint8_t>(InfoPage::kConfigCrc));
  CHECK(crc.known);
  CHECK(crc.value == params_record_crc(TorqueLoopParams{}));
  // An unknown page is answered as unknown, with no value.
  const BoardInfoMsg none = ask(b, 20);
  CHECK_FALSE(none.known);
  CHECK(none.value == 0);
  CHECK_FALSE(ask(b, page_of(TorqueLoopField::kNone)).known);
}

TEST_CASE("board info: a parameter page is the active set's value as binary32, and follows a commit", "[board-info]") {
  Bench b;
  b.tick({b.heartbeat()});
  for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) {
    INFO(f.key);
    const BoardInfoMsg m = ask(b, page_of(f.field));
    CHECK(m.known);
    CHECK(std::bit_cast<float>(m.value) == static_cast<float>(TorqueLoopParams{}.*(f.member)));
  }
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 8000.0f), b.param(TorqueLoopField::kNone, ParamOp::kCommit)});
  b.tick();
  REQUIRE(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kApplied));
  CHECK(std::bit_cast<float>(ask(b, page_of(TorqueLoopField::kStiffness)).value) == 8000.0f);
  TorqueLoopParams expected;
  expected.stiffness_Nm_per_rad = 8000.0;
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kConfigCrc)).value == params_record_crc(expected));
}

TEST_CASE("board info: a query for another joint is not answered, one for all is, none while enabled", "[board-info]") {
  Bench b;
  b.tick({b.heartbeat()});
  std::size_t from = b.sent.size();
  b.tick({query(0, 3)});
  CHECK(infos(b, from).empty());
  b.tick({query(0, 2)});
  CHECK(infos(b, from).size() == 1);
  b.to_enabled();
  from = b.sent.size();
  b.tick({b.command(0.0), query(0)});
  CHECK(infos(b, from).empty());
  CHECK(b.app.state() == JointState::kEnabled);
}

TEST_CASE("board info: the stream counters page says where each stream stands, so a new client continues it", "[board-info]") {
  Bench b;
  b.tick({b.heartbeat()});
  CHECK(ask(b, static_cast<std::uint8_t>(InfoPage::kStreamCounters)).value == 0);  // nothing synchronized yet
  b.param_counter = 40;
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 9000.0f)});
  b.control_counter = 200;
  b.tick({b.control(ControlCommand::kDisable)});
  const std::uint32_t page = ask(b, static_cast<std::uint8_t>(InfoPage::kStreamCounters)).value;
  CHECK((page & 0xFFu) == 200);
  CHECK(((page >> 8) & 0xFFu) == 40);
  CHECK((page >> 24) == 0x3u);  // control and parameter streams synchronized, the scope's not
  // A client that starts at the counter after the page's is accepted at once.
  b.param_counter = static_cast<std::uint8_t>(((page >> 8) & 0xFFu) + 1);
  const std::size_t from = b.sent.size();
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kStage, 25.0f)});
  CHECK(ack_after(b, from).status == static_cast<std::uint8_t>(AckStatus::kStaged));
  // A replayed query is answered again (read-only: its counter is not a stream).
  CHECK(ask(b, 0).counter == ask(b, 0).counter);
}

TEST_CASE("params save: refused by name without storage, with the wrong key, while enabled", "[board-info]") {
  Bench b;
  b.tick({b.heartbeat()});
  std::size_t from = b.sent.size();
  b.tick({save_frame(b)});
  CHECK(ack_after(b, from).status == static_cast<std::uint8_t>(AckStatus::kNoStorage));

  hal::sim::SimFlash flash(2);
  fw::FlashParamsStorage storage(flash, 0);
  fw::JointAppConfig c;
  c.storage = &storage;
  Bench s(2, false, c);
  s.tick({s.heartbeat()});
  from = s.sent.size();
  s.tick({save_frame(s, 0x65766172u)});
  CHECK(ack_after(s, from).status == static_cast<std::uint8_t>(AckStatus::kUnknownParam));
  s.to_enabled();
  from = s.sent.size();
  s.tick({s.command(0.0), save_frame(s)});
  CHECK(ack_after(s, from).status == static_cast<std::uint8_t>(AckStatus::kNotWhileEnabled));
  CHECK(flash.operations() == 0);
}

TEST_CASE("params save: a storage that refuses to start is a save failed, and nothing waits for it", "[board-info]") {
  struct Refusing final : fw::ParamsStorage {
    int steps = 0;
    bool begin_save(const TorqueLoopParams&) override { return false; }
    Step step() override {
      ++steps;
      return Step::kBusy;
    }
  } refusing;
  fw::JointAppConfig c;
  c.storage = &refusing;
  Bench b(2, false, c);
  b.tick({b.heartbeat()});
  std::size_t from = b.sent.size();
  b.tick({save_frame(b)});
  CHECK(ack_after(b, from).status == static_cast<std::uint8_t>(AckStatus::kSaveFailed));
  from = b.sent.size();
  b.tick({b.param(TorqueLoopField::kDamping, ParamOp::kStage, 30.0f)});  // not held back: no save under way
  CHECK(ack_after(b, from, 1).status == static_cast<std::uint8_t>(AckStatus::kStaged));
  CHECK(refusing.steps == 0);
}

TEST_CASE("params save: the active set into flash one operation a tick, and a board boots from it", "[board-info]") {
  hal::sim::SimFlash flash(2);
  fw::FlashParamsStorage storage(flash, 0);
  fw::JointAppConfig c;
  c.storage = &storage;
  Bench b(2, false, c);
  b.tick({b.heartbeat()});
  b.tick({b.param(TorqueLoopField::kStiffness, ParamOp::kStage, 7500.0f), b.param(TorqueLoopField::kNone, ParamOp::kCommit)});
  b.tick();
  REQUIRE(b.last_ack().status == static_cast<std::uint8_t>(AckStatus::kApplied));
  const std::uint32_t crc = ask(b, static_cast<std::uint8_t>(InfoPage::kConfigCrc)).value;
  std::size_t from = b.sent.size();
  b.tick({save_frame(b), b.param(TorqueLoopField::kDamping, ParamOp::kStage, 30.0f)});  // the stage waits for the save
  const ParamAckMsg saved = ack_after(b, from);
  CHECK(saved.status == static_cast<std::uint8_t>(AckStatus::kSaved));
  CHECK(saved.param == kSaveParam);
  // An erase and the record's double words, one a tick: the save took that many ticks, no fewer.
  CHECK(flash.erases() == 1);
  CHECK(flash.programs() == static_cast<std::uint64_t>(2 + (kJointParamsRecordBytes + 7) / 8));
  from = b.sent.size();
  CHECK(ack_after(b, from).status == static_cast<std::uint8_t>(AckStatus::kStaged));  // then the held frame

  // A board powered up on this flash: the saved set, the same configuration CRC.
  fw::JointAppConfig boot;
  const auto loaded = storage.load(boot.params);
  REQUIRE(loaded.found);
  REQUIRE(loaded.check.ok());
  CHECK(boot.params.stiffness_Nm_per_rad == 7500.0);
  Bench again(2, false, boot);
  again.tick({again.heartbeat()});
  CHECK(ask(again, static_cast<std::uint8_t>(InfoPage::kConfigCrc)).value == crc);
}

TEST_CASE("params save: a power cut at every operation of a save is a refusal, and the flash holds the old set or the new", "[board-info]") {
  TorqueLoopParams before, after;
  after.stiffness_Nm_per_rad = 6000.0;
  const std::uint64_t operations = 2 + (kJointParamsRecordBytes + 7) / 8 + 1;  // erase, payload, two header words
  for (std::uint64_t cut = 0; cut < operations; ++cut) {
    INFO("cut at operation " << cut);
    hal::sim::SimFlash flash(2);
    fw::FlashParamsStorage storage(flash, 0);
    REQUIRE(storage.begin_save(before));
    while (storage.step() == fw::ParamsStorage::Step::kBusy) {
    }
    fw::JointAppConfig c;
    c.params = after;
    c.storage = &storage;
    Bench b(2, false, c);
    b.tick({b.heartbeat()});
    flash.cut_power_at(cut, hal::sim::SimFlash::CutMode::kUnreadable);
    const std::size_t from = b.sent.size();
    b.tick({save_frame(b)});
    const ParamAckMsg a = ack_after(b, from);
    CHECK(a.status == static_cast<std::uint8_t>(AckStatus::kSaveFailed));
    flash.power_on();
    TorqueLoopParams read;
    const auto loaded = storage.load(read);
    REQUIRE(loaded.found);
    REQUIRE(loaded.check.ok());
    // The last operation is the magic word: a cut there leaves the new record's word torn, so the old stands.
    CHECK(read.stiffness_Nm_per_rad == before.stiffness_Nm_per_rad);
  }
}

TEST_CASE("firmware update: the application takes a begin only with the motor off and the brake on, then asks for its bootloader",
          "[board-info]") {
  const auto begin = [](std::uint8_t counter) { return encode_boot_command({BootOp::kBegin, 32768, counter}, 2); };
  const auto last_boot_status = [](const Bench& b) {
    for (auto it = b.sent.rbegin(); it != b.sent.rend(); ++it) {
      BootStatusMsg s;
      if (decode_boot_status(*it, 2, s) == DecodeStatus::kOk) return s;
    }
    FAIL("no boot status");
    return BootStatusMsg{};
  };
  Bench enabled;
  enabled.to_enabled();
  enabled.tick({enabled.command(0.0), begin(4)});
  BootStatusMsg s = last_boot_status(enabled);
  CHECK(s.phase == BootPhase::kApplication);
  CHECK(s.detail == 0);
  CHECK(s.counter == 4);
  CHECK_FALSE(enabled.app.bootloader_requested());
  CHECK(enabled.app.state() == JointState::kEnabled);
  // A status or an end is never an entry.
  Bench ready;
  ready.tick({ready.heartbeat()});
  ready.tick({encode_boot_command({BootOp::kStatus, 0, 1}, 2), encode_boot_command({BootOp::kEnd, 0, 2}, 2)});
  CHECK_FALSE(ready.app.bootloader_requested());
  ready.tick({begin(9)});
  s = last_boot_status(ready);
  CHECK(s.phase == BootPhase::kApplication);
  CHECK(s.detail == 1);
  CHECK(s.received == 0);  // nothing of an image is taken here: the bootloader takes it
  CHECK(ready.app.bootloader_requested());
  CHECK(ready.app.state() == JointState::kReady);  // brake on, motor off
  CHECK(ready.last.brake);
}
