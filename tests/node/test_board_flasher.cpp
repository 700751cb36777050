// The flasher (flex/boards/board_flasher.hpp) against 7 boards in their bootloaders on the
// simulated bus (sim_update_bus.hpp), in simulated time: all flashed at once within the issue's
// 2 s for 32 KiB on CAN FD (1 / 5 Mbit/s) and on classic CAN (1 Mbit/s) with the G4's flash
// times; frames corrupted on the bus
// resent from where each board stands; a power cut at every k-th flash operation of one board,
// which then starts its old image and takes the update again; a wrong image refused by name
// everywhere, the old image still starting.
#include <catch2/catch.hpp>
#include <random>
#include <vector>

#include "flex/boards/board_flasher.hpp"
#include "flex/boards/sim_update_bus.hpp"

using namespace flex;

namespace {

const std::vector<std::uint8_t> kKey(32, 0x5A);

std::vector<std::uint8_t> signed_image(std::uint32_t version, std::size_t body_bytes, const std::vector<std::uint8_t>& key = kKey) {
  std::mt19937 rng(version);
  std::vector<std::uint8_t> image(boot::kImageHeaderBytes + body_bytes);
  for (std::size_t i = boot::kImageHeaderBytes; i < image.size(); ++i) image[i] = static_cast<std::uint8_t>(rng());
  std::uint8_t header[boot::kImageHeaderBytes];
  boot::write_image_header({boot::HardwareType::kStm32G474, version, 7, static_cast<std::uint32_t>(body_bytes), 0},
                           image.data() + boot::kImageHeaderBytes, key.data(), key.size(), header);
  std::copy(header, header + boot::kImageHeaderBytes, image.begin());
  return image;
}

boards::SimUpdateOptions options(std::uint32_t slot_kib = 32) {
  boards::SimUpdateOptions o;
  o.layout = boards::sim_slot_layout(slot_kib, o.flash_pages);
  o.key = kKey;
  return o;
}

const std::vector<int> kAll = {1, 2, 3, 4, 5, 6, 7};

// Every board runs `version` (a reboot after the update; confirmed).
void require_running(boards::SimUpdateBus& bus, std::uint32_t version) {
  for (const int j : kAll) {
    INFO("joint " << j);
    const auto b = bus.reboot(j);
    REQUIRE(b.start);
    CHECK(b.info.version == version);
    bus.board(j).confirm();
  }
}

}  // namespace

TEST_CASE("flasher: 7 boards, a 32 KiB image, CAN FD: within 2 s, every board verified and started", "[flash]") {
  boards::SimUpdateBus bus(options());
  const auto v1 = signed_image(0x00010000, 32 * 1024 - boot::kImageHeaderBytes);
  const boards::FlashReport first = boards::flash_image(bus, kAll, v1);
  REQUIRE(first.all_ok());
  require_running(bus, 0x00010000);
  const auto v2 = signed_image(0x00020000, 32 * 1024 - boot::kImageHeaderBytes);
  const double bus_before = bus.bus().stats().busy_s, flash_before = bus.flash(1).busy_s();
  const boards::FlashReport r = boards::flash_image(bus, kAll, v2);
  INFO(r.elapsed_s << " s end to end, bus busy " << bus.bus().stats().busy_s - bus_before << " s, board 1's flash busy "
                   << bus.flash(1).busy_s() - flash_before << " s");
  REQUIRE(r.all_ok());
  CHECK(r.elapsed_s <= 2.0);
  CHECK(r.passes == 1);
  CHECK(r.data_frames == (v2.size() + 55) / 56);
  CHECK(r.resent_frames == 0);
  // The flash's own time is most of it: 16 page erases and 4096 double words, each board in parallel.
  CHECK(bus.flash(1).busy_s() - flash_before > 0.6);
  require_running(bus, 0x00020000);
}

TEST_CASE("flasher: 7 boards, a 32 KiB image, classic CAN at 1 Mbit/s: within 2 s, bus-bound", "[flash]") {
  auto o = options();
  o.bus.fd = false;
  boards::SimUpdateBus bus(o);
  boards::FlashOptions fo;
  fo.classic = true;
  REQUIRE(boards::flash_image(bus, kAll, signed_image(0x00010000, 32 * 1024 - boot::kImageHeaderBytes), fo).all_ok());
  require_running(bus, 0x00010000);
  const auto v2 = signed_image(0x00020000, 32 * 1024 - boot::kImageHeaderBytes);
  const double bus_before = bus.bus().stats().busy_s, flash_before = bus.flash(1).busy_s();
  const boards::FlashReport r = boards::flash_image(bus, kAll, v2, fo);
  const double bus_s = bus.bus().stats().busy_s - bus_before, flash_s = bus.flash(1).busy_s() - flash_before;
  INFO(r.elapsed_s << " s end to end, bus busy " << bus_s << " s, board 1's flash busy " << flash_s << " s");
  REQUIRE(r.all_ok());
  CHECK(r.elapsed_s <= 2.0);
  CHECK(r.passes == 1);
  CHECK(r.data_frames == (v2.size() + 4) / 5);
  CHECK(r.resent_frames == 0);
  CHECK(bus_s > flash_s);  // the bus, not the flash, is the limit on classic CAN
  require_running(bus, 0x00020000);
}

TEST_CASE("flasher: frames corrupted on the bus are resent from where each board stands, FD and classic", "[flash]") {
  for (const bool classic : {false, true}) {
  INFO((classic ? "classic CAN" : "CAN FD"));
  auto o = options(8);
  o.bus.fd = !classic;
  o.bus.corruption_probability = 0.02;
  o.bus.seed = 7;
  boards::SimUpdateBus bus(o);
  const auto image = signed_image(3, 8000);
  boards::FlashOptions fo;
  fo.classic = classic;
  const boards::FlashReport r = boards::flash_image(bus, kAll, image, fo);
  std::string messages;
  for (const auto& b : r.boards) messages += b.message + "; ";
  INFO(messages);
  CHECK(r.all_ok());
  CHECK(r.passes > 1);
  CHECK(r.resent_frames > 0);
  std::uint32_t rejected = 0;
  for (const int j : kAll) rejected += bus.board(j).rejected();
  CHECK(rejected > 0);
  require_running(bus, 3);
  }
}

TEST_CASE("flasher: a power cut at every k-th flash operation of a board: it starts its old image, then takes the update",
          "[flash]") {
  const auto v1 = signed_image(1, 3000), v2 = signed_image(2, 3000);
  boards::SimUpdateBus probe(options(4));
  REQUIRE(boards::flash_image(probe, {4}, v1).all_ok());
  probe.reboot(4);
  probe.board(4).confirm();
  const std::uint64_t before = probe.flash(4).operations();
  REQUIRE(boards::flash_image(probe, {4}, v2).all_ok());
  const std::uint64_t operations = probe.flash(4).operations() - before;
  int cuts = 0;
  for (std::uint64_t cut = 0; cut < operations; cut += 37) {
    INFO("cut at operation " << cut << " of " << operations);
    boards::SimUpdateBus bus(options(4));
    REQUIRE(boards::flash_image(bus, {4}, v1).all_ok());
    bus.reboot(4);
    bus.board(4).confirm();
    bus.flash(4).cut_power_at(cut, hal::sim::SimFlash::CutMode::kUnreadable);
    const boards::FlashReport r = boards::flash_image(bus, {4}, v2);
    CHECK_FALSE(r.all_ok());
    bus.flash(4).power_on();
    const auto b = bus.reboot(4);
    REQUIRE(b.start);
    CHECK(b.info.version == 1);
    const boards::FlashReport again = boards::flash_image(bus, {4}, v2);
    INFO(again.boards.at(0).message);
    CHECK(again.all_ok());
    CHECK(bus.reboot(4).info.version == 2);
    ++cuts;
  }
  CHECK(cuts > 10);
}

TEST_CASE("flasher: an image signed with another key is refused by name on every board, the old image stays", "[flash]") {
  boards::SimUpdateBus bus(options(4));
  REQUIRE(boards::flash_image(bus, kAll, signed_image(1, 2000)).all_ok());
  require_running(bus, 1);
  const boards::FlashReport r = boards::flash_image(bus, kAll, signed_image(2, 2000, std::vector<std::uint8_t>(32, 1)));
  CHECK_FALSE(r.all_ok());
  for (const auto& b : r.boards) {
    CHECK(b.phase == protocol::BootPhase::kRefused);
    CHECK(b.message == "joint " + std::to_string(b.joint) + ": the image's signature does not verify with this robot's key");
  }
  require_running(bus, 1);
}
