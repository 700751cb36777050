// The persistent configuration on the STM32G4 flash model: the model's rules, and a power cut at
// every single program and erase of a save, both ways a cut can tear, over several generations of
// records: what the board loads after power returns is the old record or the new one, whole,
// never a mix and never none.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "flex/common/joint_params_record.hpp"
#include "flex/firmware/config_store.hpp"
#include "flex/hal/sim/sim_flash.hpp"

using flex::fw::ConfigStore;
using flex::hal::FlashStatus;
using flex::hal::sim::SimFlash;

namespace {

// Generation g's payload: its length and every byte depend on g (some all-ones words among them,
// which a save leaves erased).
std::vector<std::uint8_t> payload(int g) {
  std::vector<std::uint8_t> p(static_cast<std::size_t>(40 + 13 * g));
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = (i / 8) % 3 == 1 ? 0xFF : static_cast<std::uint8_t>(g * 31 + i * 7);
  return p;
}

std::vector<std::uint8_t> load(SimFlash& flash, std::uint16_t* format = nullptr) {
  ConfigStore<SimFlash> store(flash, 2048);
  std::vector<std::uint8_t> out(store.capacity_bytes());
  const auto got = store.load(out.data(), out.size());
  if (!got.found) return {};
  if (format != nullptr) *format = got.format;
  out.resize(got.bytes);
  return out;
}

FlashStatus save(SimFlash& flash, const std::vector<std::uint8_t>& p, std::uint16_t format) {
  ConfigStore<SimFlash> store(flash, 2048);
  return store.save(p.data(), static_cast<std::uint16_t>(p.size()), format);
}

}  // namespace

TEST_CASE("flash model: the STM32G4's rules: erased to 0xFF, a double word programmed once, aligned", "[config-store]") {
  SimFlash f(2);
  std::uint8_t b[8];
  REQUIRE(f.read(0, b, 8) == FlashStatus::kOk);
  CHECK(b[0] == 0xFF);
  CHECK(f.program(4, 1) == FlashStatus::kMisaligned);
  CHECK(f.program(0, 0x0123456789ABCDEFull) == FlashStatus::kOk);
  CHECK(f.program(0, 0x1) == FlashStatus::kNotErased);  // PROGERR
  CHECK(f.program(0, 0) == FlashStatus::kOk);            // all zeros is allowed
  CHECK(f.erase_page(100) == FlashStatus::kMisaligned);
  CHECK(f.erase_page(4096) == FlashStatus::kOutOfRange);
  CHECK(f.read(4090, b, 8) == FlashStatus::kOutOfRange);
  REQUIRE(f.erase_page(0) == FlashStatus::kOk);
  CHECK(f.program(0, 0x1) == FlashStatus::kOk);
  CHECK(f.busy_s() == Approx(3 * 81.7e-6 + 22.0e-3));
}

TEST_CASE("flash model: a cut program or erase leaves what the model says and the flash unpowered", "[config-store]") {
  SimFlash f(1);
  f.cut_power_at(0, SimFlash::CutMode::kUnreadable);
  CHECK(f.program(8, 0) == FlashStatus::kPowerLost);
  CHECK(f.program(16, 0) == FlashStatus::kPowerLost);  // nothing more happens
  f.power_on();
  std::uint8_t b[8];
  CHECK(f.read(8, b, 8) == FlashStatus::kEccError);
  CHECK(f.read(16, b, 8) == FlashStatus::kOk);
  f.cut_power_at(0, SimFlash::CutMode::kMixed);
  CHECK(f.program(24, 0) == FlashStatus::kPowerLost);
  f.power_on();
  REQUIRE(f.read(24, b, 8) == FlashStatus::kOk);
  CHECK((b[0] == 0 && b[3] == 0 && b[4] == 0xFF && b[7] == 0xFF));  // half programmed, readable
  f.cut_power_at(0, SimFlash::CutMode::kUnreadable);
  CHECK(f.erase_page(0) == FlashStatus::kPowerLost);
  f.power_on();
  CHECK(f.read(8, b, 8) == FlashStatus::kOk);            // the first half erased
  CHECK(b[0] == 0xFF);
  CHECK(f.read(1024, b, 8) == FlashStatus::kEccError);   // where the erase stopped
  CHECK(f.read(1032, b, 8) == FlashStatus::kOk);         // the second half as it was
}

TEST_CASE("config store: a saved record loads back, the newest of two wins, nothing saved loads nothing", "[config-store]") {
  SimFlash f(3);
  CHECK(load(f).empty());
  for (int g = 0; g < 5; ++g) {
    REQUIRE(save(f, payload(g), static_cast<std::uint16_t>(g)) == FlashStatus::kOk);
    std::uint16_t format = 99;
    CHECK(load(f, &format) == payload(g));
    CHECK(format == g);
  }
  // A payload larger than a page's room is refused and changes nothing.
  ConfigStore<SimFlash> store(f, 2048);
  std::vector<std::uint8_t> big(store.capacity_bytes() + 1, 1);
  CHECK(store.save(big.data(), static_cast<std::uint16_t>(big.size()), 0) == FlashStatus::kOutOfRange);
  CHECK(load(f) == payload(4));
}

TEST_CASE("config store: a power cut at every program and erase of a save leaves the old record or the new one", "[config-store]") {
  int cut_points = 0, old_kept = 0, new_kept = 0;
  for (const auto mode : {SimFlash::CutMode::kUnreadable, SimFlash::CutMode::kMixed}) {
    for (int generations = 1; generations <= 4; ++generations) {
      // The flash after `generations` complete saves (both pages used from the second on).
      SimFlash before(3);
      for (int g = 0; g < generations; ++g) REQUIRE(save(before, payload(g), static_cast<std::uint16_t>(g)) == FlashStatus::kOk);
      const std::vector<std::uint8_t> old = payload(generations - 1), next = payload(generations);
      // How many operations the next save takes: every one of them is cut in turn.
      SimFlash count = before;
      const std::uint64_t ops_before = count.operations();
      REQUIRE(save(count, next, 7) == FlashStatus::kOk);
      const std::uint64_t ops = count.operations() - ops_before;
      REQUIRE(ops >= 3);  // an erase, the payload, two header words
      for (std::uint64_t cut = 0; cut < ops; ++cut) {
        SimFlash f = before;
        f.cut_power_at(cut, mode);
        CHECK(save(f, next, 7) == FlashStatus::kPowerLost);
        f.power_on();
        const std::vector<std::uint8_t> got = load(f);
        INFO("generations " << generations << ", cut at operation " << cut << " of " << ops);
        REQUIRE((got == old || got == next));
        ++cut_points;
        (got == old ? old_kept : new_kept) += 1;
        // And the board saves again after the cut: the store recovers whatever the cut left.
        REQUIRE(save(f, payload(9), 9) == FlashStatus::kOk);
        CHECK(load(f) == payload(9));
      }
    }
  }
  INFO("cut points " << cut_points << ": old kept " << old_kept << ", new kept " << new_kept);
  CHECK(cut_points > 50);
  CHECK(new_kept == 0);  // the record counts from its last word on, and a cut word is never whole
  CHECK(old_kept == cut_points);
}

TEST_CASE("config store: a cut during the very first save leaves no record: the image's defaults stand", "[config-store]") {
  for (std::uint64_t cut = 0; cut < 4; ++cut) {
    SimFlash f(3);
    f.cut_power_at(cut, SimFlash::CutMode::kMixed);
    CHECK(save(f, payload(0), 0) == FlashStatus::kPowerLost);
    f.power_on();
    CHECK(load(f).empty());
  }
}

TEST_CASE("config store: a save is one flash operation a step, the old record readable until the last", "[config-store]") {
  SimFlash f(3);
  REQUIRE(save(f, payload(0), 0) == FlashStatus::kOk);
  ConfigStore<SimFlash> store(f, 2048);
  const std::vector<std::uint8_t> next = payload(1);
  REQUIRE(store.begin_save(next.data(), static_cast<std::uint16_t>(next.size()), 1) == FlashStatus::kOk);
  int steps = 0;
  while (store.saving()) {
    CHECK(load(f) == payload(0));  // between steps the board reads its configuration as it was
    const std::uint64_t before = f.operations();
    REQUIRE(store.step() == FlashStatus::kOk);
    CHECK(f.operations() - before <= 1);
    ++steps;
  }
  CHECK(load(f) == next);
  CHECK(steps > 3);
  CHECK(store.step() == FlashStatus::kOk);  // idle: nothing happens
}

TEST_CASE("config store: the torque-loop parameters as a record: exact round trip, validated, a CRC every field moves", "[config-store]") {
  flex::TorqueLoopParams p;
  p.stiffness_Nm_per_rad = 12345.678;
  p.tau_dot_cutoff_hz = 271.5;
  std::uint8_t record[flex::kJointParamsRecordBytes];
  flex::write_params_record(p, record);
  SimFlash f(3);
  ConfigStore<SimFlash> store(f, 2048);
  REQUIRE(store.save(record, sizeof record, flex::kJointParamsRecordFormat) == FlashStatus::kOk);
  std::uint8_t back[flex::kJointParamsRecordBytes];
  const auto got = store.load(back, sizeof back);
  REQUIRE(got.found);
  flex::TorqueLoopParams q;
  q.stiffness_Nm_per_rad = 1.0;
  REQUIRE(flex::read_params_record(back, got.bytes, got.format, q).ok());
  CHECK(std::memcmp(&p, &q, sizeof p) == 0);
  CHECK(flex::params_record_crc(q) == flex::params_record_crc(p));
  // Another format or length is not read; an invalid value is refused by its rule and field.
  CHECK_FALSE(flex::read_params_record(back, got.bytes, flex::kJointParamsRecordFormat + 1, q).known_format);
  CHECK_FALSE(flex::read_params_record(back, 64, 1, q).known_format);  // format 1: the eight torque-loop fields alone
  CHECK_FALSE(flex::read_params_record(back, got.bytes - 8, got.format, q).known_format);
  flex::TorqueLoopParams bad = p;
  bad.damping_Nms_per_rad = -1.0;
  flex::write_params_record(bad, record);
  const flex::ParamsRecordCheck refused = flex::read_params_record(record, sizeof record, flex::kJointParamsRecordFormat, q);
  CHECK(refused.known_format);
  CHECK(refused.params.field == flex::TorqueLoopField::kDamping);
  CHECK(std::memcmp(&p, &q, sizeof p) == 0);  // untouched
  // Every field of the list moves the CRC (the node compares it with ROBOT.yaml's).
  for (const flex::TorqueLoopFieldInfo& info : flex::kTorqueLoopFields) {
    flex::TorqueLoopParams changed = p;
    changed.*(info.member) = std::nextafter(changed.*(info.member), 1e9);
    INFO(info.key);
    CHECK(flex::params_record_crc(changed) != flex::params_record_crc(p));
  }
}
