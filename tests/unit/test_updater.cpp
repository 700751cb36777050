// The bootloader's firmware update (firmware/updater.hpp) on the STM32G4 flash model: a signed
// image received frame by frame into the slot that does not run, verified, its header written
// last, started on trial; the trial confirmed or, booted twice unconfirmed, returned to the
// previous image; a corrupted frame skipped and resent; every bad image refused by name with the
// old one still starting; a power cut at every flash operation of an update, each followed by a
// boot into the old image and a complete update; the configuration pages untouched throughout.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include "flex/firmware/config_store.hpp"
#include "flex/firmware/updater.hpp"
#include "flex/hal/sim/sim_flash.hpp"

using namespace flex;
using protocol::BootPhase;
using protocol::CanFrame;

namespace {

constexpr std::uint32_t kPage = hal::sim::SimFlash::kG474PageBytes;
// Slots of 6 pages (12 KiB), the boot record's two pages, the configuration's two.
const fw::SlotLayout kLayout{{0, 6 * kPage}, 6 * kPage, 256, 12 * kPage};
constexpr std::uint32_t kConfigOffset = 14 * kPage;
constexpr std::uint32_t kPages = 16;
constexpr int kJoint = 3;
const std::vector<std::uint8_t> kKey = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};

std::vector<std::uint8_t> make_image(std::uint32_t version, std::size_t body_bytes, const std::vector<std::uint8_t>& key = kKey,
                                     boot::HardwareType hw = boot::HardwareType::kStm32G474, std::uint32_t link_address = 0) {
  std::mt19937 rng(version);
  std::vector<std::uint8_t> image(boot::kImageHeaderBytes + body_bytes);
  for (std::size_t i = boot::kImageHeaderBytes; i < image.size(); ++i) image[i] = static_cast<std::uint8_t>(rng());
  boot::ImageInfo info{hw, version, 0x1234, static_cast<std::uint32_t>(body_bytes), 0, link_address};
  std::uint8_t header[boot::kImageHeaderBytes];
  boot::write_image_header(info, image.data() + boot::kImageHeaderBytes, key.data(), key.size(), header);
  std::copy(header, header + boot::kImageHeaderBytes, image.begin());
  return image;
}

std::uint32_t crc_of(const std::vector<std::uint8_t>& image) {
  protocol::Crc32P4 c;
  c.add(image.data(), image.size());
  return c.value();
}

// As an SWD probe puts it there at the factory: the image in slot 0, nothing else.
void factory_program(hal::sim::SimFlash& flash, const std::vector<std::uint8_t>& image) {
  for (std::uint32_t p = 0; p < kLayout.slot_bytes; p += kPage) REQUIRE(flash.erase_page(kLayout.slot_offset[0] + p) == hal::FlashStatus::kOk);
  const auto program = [&](std::uint32_t at, const std::uint8_t* bytes, std::size_t n) {
    for (std::size_t o = 0; o < n; o += 8) {
      std::uint64_t w = ~std::uint64_t{0};
      for (std::size_t b = 0; b < 8 && o + b < n; ++b) {
        w &= ~(std::uint64_t{0xFF} << (8 * b));
        w |= std::uint64_t{bytes[o + b]} << (8 * b);
      }
      if (w != ~std::uint64_t{0}) REQUIRE(flash.program(static_cast<std::uint32_t>(at + o), w) == hal::FlashStatus::kOk);
    }
  };
  program(kLayout.slot_offset[0] + kLayout.body_offset, image.data() + boot::kImageHeaderBytes, image.size() - boot::kImageHeaderBytes);
  program(kLayout.slot_offset[0], image.data(), boot::kImageHeaderBytes);
}

using Updater = fw::Updater<hal::sim::SimFlash>;

Updater board(hal::sim::SimFlash& flash) {
  return Updater(flash, kLayout, boot::HardwareType::kStm32G474, kKey.data(), kKey.size(), kJoint);
}

// A board whose slot 0 holds version 1 (a 3,000-byte body), after its bootloader's power-up.
Updater running_board(hal::sim::SimFlash& flash) {
  factory_program(flash, make_image(1, 3000));
  Updater u = board(flash);
  u.decide_boot();
  return u;
}

protocol::BootStatusMsg command(Updater& u, protocol::BootOp op, std::uint32_t value = 0) {
  static std::uint8_t counter = 0;
  CanFrame out;
  REQUIRE(u.receive(protocol::encode_boot_command({op, value, counter++}, kJoint), out));
  protocol::BootStatusMsg s;
  REQUIRE(protocol::decode_boot_status(out, kJoint, s) == protocol::DecodeStatus::kOk);
  return s;
}

CanFrame data_frame(const std::vector<std::uint8_t>& image, std::uint32_t offset) {
  protocol::BootDataMsg d;
  d.offset = offset;
  for (int i = 0; i < protocol::kBootDataBytes; ++i) d.data[i] = offset + i < image.size() ? image[offset + i] : 0xFF;
  return protocol::encode_boot_data(d);
}

CanFrame classic_frame(const std::vector<std::uint8_t>& image, std::uint32_t index) {
  protocol::BootDataClassicMsg d;
  d.index = static_cast<std::uint16_t>(index);
  for (int i = 0; i < protocol::kBootDataClassicBytes; ++i) {
    const std::size_t o = std::size_t{index} * protocol::kBootDataClassicBytes + static_cast<std::size_t>(i);
    d.data[i] = o < image.size() ? image[o] : 0xFF;
  }
  return protocol::encode_boot_data_classic(d);
}

// begin, the erase stepped, every data frame, end: the board's phase after it (stops early when
// the flash refuses).
BootPhase transfer(Updater& u, const std::vector<std::uint8_t>& image, std::uint32_t end_crc) {
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(image.size()));
  CanFrame out;
  while (u.phase() == BootPhase::kErasing) u.step(out);
  for (std::uint32_t o = 0; o < image.size() && u.phase() == BootPhase::kReceiving; o += protocol::kBootDataBytes) {
    u.receive(data_frame(image, o), out);
  }
  if (u.phase() != BootPhase::kReceiving) return u.phase();
  return command(u, protocol::BootOp::kEnd, end_crc).phase;
}

std::vector<std::uint8_t> config_record() { return {'c', 'o', 'n', 'f', 'i', 'g', 0, 1}; }

}  // namespace

TEST_CASE("updater: a signed image into the other slot, verified, started on trial, confirmed", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  fw::ConfigStore<hal::sim::SimFlash> config(flash, kConfigOffset);
  REQUIRE(config.save(config_record().data(), 8, 1) == hal::FlashStatus::kOk);
  const auto v1 = make_image(0x00010000, 5000), v2 = make_image(0x00020000, 9001);
  factory_program(flash, v1);
  {
    Updater u = board(flash);
    const auto b = u.decide_boot();
    REQUIRE(b.start);
    CHECK(b.slot == 0);
    CHECK(b.info.version == 0x00010000u);
    CHECK(transfer(u, v2, crc_of(v2)) == BootPhase::kVerified);
    CHECK(u.target_slot() == 1);
    CHECK(u.received() == v2.size());
    CHECK(command(u, protocol::BootOp::kStart).phase == BootPhase::kVerified);
    CHECK(u.start_requested());
  }
  {
    Updater u = board(flash);  // the reset into the new image
    const auto b = u.decide_boot();
    CHECK(b.start);
    CHECK(b.slot == 1);
    CHECK(b.info.version == 0x00020000u);
    CHECK(u.record().trial);
    CHECK(u.confirm());
  }
  Updater u = board(flash);
  const auto b = u.decide_boot();
  CHECK(b.slot == 1);
  CHECK_FALSE(b.reverted);
  CHECK_FALSE(u.record().trial);
  std::uint8_t kept[8];
  REQUIRE(config.load(kept, 8).found);
  CHECK(std::vector<std::uint8_t>(kept, kept + 8) == config_record());
}

TEST_CASE("updater: classic boot data, 5 bytes a frame, fills the double words in order: the same image verified", "[updater]") {
  hal::sim::SimFlash flash(kPages), fd_flash(kPages);
  factory_program(flash, make_image(1, 3000));
  factory_program(fd_flash, make_image(1, 3000));
  const auto v2 = make_image(2, 3001);  // an odd length: the last double word is partial
  Updater u = board(flash), fd = board(fd_flash);
  u.decide_boot();
  fd.decide_boot();
  REQUIRE(transfer(fd, v2, crc_of(v2)) == BootPhase::kVerified);
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(v2.size()));
  CanFrame out;
  while (u.phase() == BootPhase::kErasing) u.step(out);
  const auto frame = [&](std::uint32_t index) { return classic_frame(v2, index); };
  const auto frames = static_cast<std::uint32_t>((v2.size() + 4) / 5);
  for (std::uint32_t k = 0; k < frames; ++k) {
    if (k == 100) u.receive(frame(101), out);  // one ahead: skipped, the board waits for 100
    u.receive(frame(k), out);
  }
  CHECK(u.skipped() == 1);
  CHECK(u.received() == v2.size());
  CHECK(command(u, protocol::BootOp::kEnd, crc_of(v2)).phase == BootPhase::kVerified);
  CHECK(flash.bytes() == fd_flash.bytes());  // byte for byte what the FD frames wrote
}

TEST_CASE("updater: an image that never confirms itself: its second boot returns to the previous one", "[updater]") {
  for (const int starts : {1, 2}) {
  INFO(starts << " start command(s): a repeated start (its answer lost) keeps the image to return to");
  hal::sim::SimFlash flash(kPages);
  factory_program(flash, make_image(0x00010000, 3000));
  const auto v2 = make_image(0x00020000, 3000);
  {
    Updater u = board(flash);
    u.decide_boot();
    REQUIRE(transfer(u, v2, crc_of(v2)) == BootPhase::kVerified);
    for (int k = 0; k < starts; ++k) command(u, protocol::BootOp::kStart);
    CHECK(u.record().previous == 0);
  }
  {
    Updater u = board(flash);
    const auto b = u.decide_boot();
    CHECK(b.slot == 1);  // on trial; it resets (its trial time ended, or the watchdog) without confirming
    CHECK_FALSE(b.reverted);
  }
  Updater u = board(flash);
  const auto b = u.decide_boot();
  CHECK(b.reverted);
  CHECK(b.slot == 0);
  CHECK(b.info.version == 0x00010000u);
  CHECK_FALSE(u.record().trial);
  }
}

TEST_CASE("updater: a corrupted data frame is skipped, the next frames wait for it, its resend completes the image", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  factory_program(flash, make_image(1, 2000));
  const auto v2 = make_image(2, 2000);
  Updater u = board(flash);
  u.decide_boot();
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(v2.size()));
  CanFrame out;
  while (u.phase() == BootPhase::kErasing) u.step(out);
  CanFrame bad = data_frame(v2, 2 * 56);
  bad.data[10] ^= 0x04;  // on the bus: its CRC-32 fails
  for (std::uint32_t o = 0; o < v2.size(); o += 56) u.receive(o == 2 * 56 ? bad : data_frame(v2, o), out);
  CHECK(u.rejected() == 1);
  CHECK(u.received() == 2 * 56);  // it waits at the lost frame; the later ones were skipped
  CHECK(u.skipped() > 0);
  for (std::uint32_t o = u.received(); o < v2.size(); o += 56) u.receive(data_frame(v2, o), out);  // from where its status says
  CHECK(command(u, protocol::BootOp::kEnd, crc_of(v2)).phase == BootPhase::kVerified);
}

TEST_CASE("updater: every bad image is refused by name and the old image still starts", "[updater]") {
  const auto v1 = make_image(1, 4000);
  struct Bad {
    const char* what;
    std::vector<std::uint8_t> image;
    std::uint8_t detail;
    bool transfer_crc_of_image = true;
  };
  auto flipped = make_image(2, 4000);
  flipped[boot::kImageHeaderBytes + 1234] ^= 0x01;  // one bit of the body: the body CRC fails
  auto truncated = make_image(2, 4000);
  truncated.resize(3000);  // shorter than its header says
  const std::vector<Bad> bads = {
      {"unsigned", make_image(2, 4000, {}), static_cast<std::uint8_t>(boot::ImageCheck::kUnsigned)},
      {"another robot's key", make_image(2, 4000, std::vector<std::uint8_t>(16, 0xAA)), static_cast<std::uint8_t>(boot::ImageCheck::kBadTag)},
      {"wrong hardware", make_image(2, 4000, kKey, boot::HardwareType::kMps2An386), static_cast<std::uint8_t>(boot::ImageCheck::kWrongHardware)},
      {"one bit flipped", flipped, static_cast<std::uint8_t>(boot::ImageCheck::kBadCrc)},
      {"truncated", truncated, static_cast<std::uint8_t>(boot::ImageCheck::kTruncated)},
      {"a transfer CRC that is not the data's", make_image(2, 4000), Updater::kTransferCrcDetail, false},
  };
  for (const Bad& bad : bads) {
    INFO(bad.what);
    hal::sim::SimFlash flash(kPages);
    factory_program(flash, v1);
    Updater u = board(flash);
    u.decide_boot();
    CHECK(transfer(u, bad.image, bad.transfer_crc_of_image ? crc_of(bad.image) : crc_of(bad.image) ^ 1) == BootPhase::kRefused);
    CHECK(u.detail() == bad.detail);
    // Nothing verified: nothing starts, and the answer keeps the refusal's reason.
    const protocol::BootStatusMsg start = command(u, protocol::BootOp::kStart);
    CHECK(start.phase == BootPhase::kRefused);
    CHECK(start.detail == bad.detail);
    CHECK(command(u, protocol::BootOp::kEnd, crc_of(bad.image)).phase == BootPhase::kRefused);
    CHECK_FALSE(u.start_requested());
    Updater again = board(flash);
    const auto b = again.decide_boot();
    CHECK(b.start);
    CHECK(b.slot == 0);
    CHECK(b.info.version == 1);
  }
  // Larger than a slot: refused at the begin, nothing erased.
  hal::sim::SimFlash flash(kPages);
  factory_program(flash, v1);
  const auto erases = flash.erases();
  Updater u = board(flash);
  CHECK(command(u, protocol::BootOp::kBegin, u.capacity_bytes() + 1).phase == BootPhase::kRefused);
  CHECK(flash.erases() == erases);
}

TEST_CASE("updater: a power cut at every flash operation of an update: the old image starts, and the next update completes", "[updater]") {
  const auto v1 = make_image(1, 1500), v2 = make_image(2, 1500);
  // The operations of one whole update, counted once: the slot's erase, the body, the header, the record.
  std::uint64_t operations = 0;
  {
    hal::sim::SimFlash flash(kPages);
    factory_program(flash, v1);
    Updater u = board(flash);
    u.decide_boot();
    const std::uint64_t before = flash.operations();
    REQUIRE(transfer(u, v2, crc_of(v2)) == BootPhase::kVerified);
    command(u, protocol::BootOp::kStart);
    operations = flash.operations() - before;
  }
  // The slot's 6 page erases, the body's double words, the header's 8, the record's erase, payload and two header words.
  REQUIRE(operations == 6 + (1500 + 7) / 8 + 8 + 4);
  int old_started = 0;
  for (const auto mode : {hal::sim::SimFlash::CutMode::kUnreadable, hal::sim::SimFlash::CutMode::kMixed}) {
    for (std::uint64_t cut = 0; cut < operations; ++cut) {
      INFO("cut at operation " << cut << (mode == hal::sim::SimFlash::CutMode::kMixed ? " (mixed)" : " (unreadable)"));
      hal::sim::SimFlash flash(kPages);
      factory_program(flash, v1);
      {
        Updater u = board(flash);
        u.decide_boot();
        flash.cut_power_at(cut, mode);
        if (transfer(u, v2, crc_of(v2)) == BootPhase::kVerified) command(u, protocol::BootOp::kStart);
      }
      flash.power_on();
      Updater after = board(flash);
      const auto b = after.decide_boot();
      REQUIRE(b.start);  // never none
      // The old image: the new one's header is written after its body, and the record that starts
      // it last of all (its magic word the update's last operation).
      CHECK(b.info.version == 1);
      old_started += b.info.version == 1 ? 1 : 0;
      REQUIRE(transfer(after, v2, crc_of(v2)) == BootPhase::kVerified);
      command(after, protocol::BootOp::kStart);
      CHECK(board(flash).decide_boot().info.version == 2);
    }
  }
  CHECK(old_started == static_cast<int>(2 * operations));
}

TEST_CASE("updater: commands out of order fail by name and start nothing, a begin after a failure starts over", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  Updater u = running_board(flash);
  const auto out_of_order = [&](protocol::BootOp op, std::uint32_t value) {
    const protocol::BootStatusMsg s = command(u, op, value);
    CHECK(s.phase == BootPhase::kFailed);
    CHECK(s.detail == Updater::kOutOfOrderDetail);
  };
  out_of_order(protocol::BootOp::kStart, 0);  // nothing received
  out_of_order(protocol::BootOp::kEnd, 0);
  const auto v2 = make_image(2, 3000);
  CHECK(command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(v2.size())).phase == BootPhase::kErasing);
  out_of_order(protocol::BootOp::kBegin, static_cast<std::uint32_t>(v2.size()));  // a second begin interrupts the first
  CHECK_FALSE(u.start_requested());
  CHECK(transfer(u, v2, crc_of(v2)) == BootPhase::kVerified);  // begins again from the failure
  Updater again = board(flash);
  CHECK(again.decide_boot().info.version == 1);  // verified, never started: the running image stays
}

TEST_CASE("updater: a command repeated with its counter (its answer lost) is answered, not done again", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  Updater u = running_board(flash);
  const auto v2 = make_image(2, 3000);
  const auto send = [&](protocol::BootOp op, std::uint32_t value, std::uint8_t counter) {
    CanFrame out;
    REQUIRE(u.receive(protocol::encode_boot_command({op, value, counter}, kJoint), out));
    protocol::BootStatusMsg s;
    REQUIRE(protocol::decode_boot_status(out, kJoint, s) == protocol::DecodeStatus::kOk);
    CHECK(s.counter == counter);
    return s;
  };
  const auto size = static_cast<std::uint32_t>(v2.size());
  CHECK(send(protocol::BootOp::kBegin, size, 40).phase == BootPhase::kErasing);
  CanFrame out;
  u.step(out);
  CHECK(send(protocol::BootOp::kBegin, size, 40).phase == BootPhase::kErasing);  // the erase goes on
  while (u.phase() == BootPhase::kErasing) u.step(out);
  for (std::uint32_t o = 0; o < v2.size(); o += protocol::kBootDataBytes) u.receive(data_frame(v2, o), out);
  CHECK(send(protocol::BootOp::kEnd, crc_of(v2), 41).phase == BootPhase::kVerified);
  CHECK(send(protocol::BootOp::kEnd, crc_of(v2), 41).phase == BootPhase::kVerified);  // the repeat: still verified
  CHECK(send(protocol::BootOp::kStart, 0, 42).phase == BootPhase::kVerified);
  CHECK(send(protocol::BootOp::kStart, 0, 42).phase == BootPhase::kVerified);
  CHECK(u.start_requested());
  // The same op with another counter is a new command: an end once verified is out of order.
  const protocol::BootStatusMsg again = send(protocol::BootOp::kEnd, crc_of(v2), 43);
  CHECK(again.phase == BootPhase::kFailed);
  CHECK(again.detail == Updater::kOutOfOrderDetail);
}

TEST_CASE("updater: an abort returns to idle with no reason, takes no more data, and a begin starts over", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  Updater u = running_board(flash);
  const auto v2 = make_image(2, 3000);
  CHECK(transfer(u, v2, crc_of(v2) ^ 1) == BootPhase::kRefused);  // a refusal: its reason is kept ...
  CHECK(u.detail() == Updater::kTransferCrcDetail);
  const protocol::BootStatusMsg aborted = command(u, protocol::BootOp::kAbort);
  CHECK(aborted.phase == BootPhase::kIdle);  // ... until an abort
  CHECK(aborted.detail == 0);
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(v2.size()));
  CanFrame out;
  while (u.phase() == BootPhase::kErasing) u.step(out);
  for (std::uint32_t o = 0; o < 5 * 56; o += 56) u.receive(data_frame(v2, o), out);
  CHECK(command(u, protocol::BootOp::kAbort).phase == BootPhase::kIdle);  // in the middle of a transfer
  u.receive(data_frame(v2, 5 * 56), out);
  CHECK(u.received() == 5 * 56);  // nothing more taken
  CHECK(command(u, protocol::BootOp::kStart).phase == BootPhase::kFailed);
  CHECK(transfer(u, v2, crc_of(v2)) == BootPhase::kVerified);
  CHECK(u.detail() == 0);
}

TEST_CASE("updater: the begin's size: from a bare header up to a whole slot, shorter or longer refused as truncated", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  Updater u = running_board(flash);
  const auto begin = [&](std::uint32_t bytes) {
    const protocol::BootStatusMsg s = command(u, protocol::BootOp::kBegin, bytes);
    command(u, protocol::BootOp::kAbort);
    return s;
  };
  const std::uint32_t header = static_cast<std::uint32_t>(boot::kImageHeaderBytes);
  for (const std::uint32_t bytes : {header, u.capacity_bytes()}) {
    INFO(bytes << " bytes");
    command(u, protocol::BootOp::kBegin, u.capacity_bytes() + 1);  // a refusal first: its reason ...
    const protocol::BootStatusMsg s = command(u, protocol::BootOp::kBegin, bytes);
    CHECK(s.phase == BootPhase::kErasing);
    CHECK(s.detail == 0);  // ... is gone with the begin that is taken
    command(u, protocol::BootOp::kAbort);
  }
  for (const std::uint32_t bytes : {std::uint32_t{0}, header - 1, u.capacity_bytes() + 1}) {
    INFO(bytes << " bytes");
    const protocol::BootStatusMsg s = begin(bytes);
    CHECK(s.phase == BootPhase::kRefused);
    CHECK(s.detail == static_cast<std::uint8_t>(boot::ImageCheck::kTruncated));
  }
}

TEST_CASE("updater: updates in a row alternate the slots, each into the one that does not run", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  factory_program(flash, make_image(1, 2000));
  for (std::uint32_t version = 2; version <= 4; ++version) {
    INFO("update to version " << version);
    const auto image = make_image(version, 2000 + version);
    {
      Updater u = board(flash);
      const int running = u.decide_boot().slot;
      REQUIRE(transfer(u, image, crc_of(image)) == BootPhase::kVerified);
      CHECK(u.target_slot() == 1 - running);
      command(u, protocol::BootOp::kStart);
    }
    Updater u = board(flash);
    const auto b = u.decide_boot();
    CHECK(b.info.version == version);
    CHECK(b.slot == static_cast<int>(1 - version % 2));  // version 2 in slot 1, 3 in slot 0, 4 in slot 1
    REQUIRE(u.confirm());
  }
}

TEST_CASE("updater: a transfer aborted inside a double word leaves nothing of it in the next image's last double word", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  Updater u = running_board(flash);
  CanFrame out;
  const auto v2 = make_image(2, 3000);
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(v2.size()));
  while (u.phase() == BootPhase::kErasing) u.step(out);
  for (std::uint32_t k = 0; k < 15; ++k) u.receive(classic_frame(v2, k), out);  // 75 bytes: 3 of the body's second double word taken
  REQUIRE(u.received() == 75u);
  command(u, protocol::BootOp::kAbort);
  const auto v3 = make_image(3, 1);  // a body of one byte: its only double word is partial
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(v3.size()));
  while (u.phase() == BootPhase::kErasing) u.step(out);
  for (std::uint32_t k = 0; k * protocol::kBootDataClassicBytes < v3.size(); ++k) u.receive(classic_frame(v3, k), out);
  REQUIRE(command(u, protocol::BootOp::kEnd, crc_of(v3)).phase == BootPhase::kVerified);
  std::uint8_t word[8];
  REQUIRE(flash.read(kLayout.slot_offset[u.target_slot()] + kLayout.body_offset, word, 8) == hal::FlashStatus::kOk);
  CHECK(word[0] == v3[boot::kImageHeaderBytes]);
  for (int b = 1; b < 8; ++b) CHECK(word[b] == 0xFF);  // erased, not the aborted transfer's bytes
}

TEST_CASE("updater: the body's double words: an all-ones one is left to the erase, the last partial one padded with 0xFF", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  Updater u = running_board(flash);
  // A body of 8 x 5 + 1 bytes whose third double word is all ones (the erased value), signed anew.
  auto image = make_image(2, 41);
  for (std::size_t b = 16; b < 24; ++b) image[boot::kImageHeaderBytes + b] = 0xFF;
  boot::ImageInfo info{boot::HardwareType::kStm32G474, 2, 0x1234, 41, 0};
  std::uint8_t header[boot::kImageHeaderBytes];
  boot::write_image_header(info, image.data() + boot::kImageHeaderBytes, kKey.data(), kKey.size(), header);
  std::copy(header, header + boot::kImageHeaderBytes, image.begin());
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(image.size()));
  CanFrame out;
  while (u.phase() == BootPhase::kErasing) u.step(out);
  const std::uint64_t before = flash.operations();
  for (std::uint32_t o = 0; o < image.size(); o += protocol::kBootDataBytes) u.receive(data_frame(image, o), out);
  CHECK(flash.operations() - before == 6 - 1);  // six double words, the all-ones one not programmed
  // A frame past the image's end is skipped, not taken.
  const std::uint32_t skipped = u.skipped();
  u.receive(data_frame(image, static_cast<std::uint32_t>(image.size())), out);
  CHECK(u.skipped() == skipped + 1);
  CHECK(u.received() == image.size());
  REQUIRE(command(u, protocol::BootOp::kEnd, crc_of(image)).phase == BootPhase::kVerified);
  std::uint8_t last[8];
  REQUIRE(flash.read(kLayout.slot_offset[u.target_slot()] + kLayout.body_offset + 40, last, 8) == hal::FlashStatus::kOk);
  CHECK(last[0] == image[boot::kImageHeaderBytes + 40]);
  for (int b = 1; b < 8; ++b) CHECK(last[b] == 0xFF);  // not the previous double word's bytes
}

TEST_CASE("updater: a board whose slots have addresses takes only an image linked for the slot it updates, refused at its first frame", "[updater]") {
  fw::SlotLayout addressed = kLayout;
  addressed.body_address[0] = 0x0800'4200;
  addressed.body_address[1] = 0x0804'0200;
  const auto linked = [&](std::uint32_t version, int slot) {
    return make_image(version, 3000, kKey, boot::HardwareType::kStm32G474, addressed.body_address[slot]);
  };
  const auto make = [&](hal::sim::SimFlash& flash) { return Updater(flash, addressed, boot::HardwareType::kStm32G474, kKey.data(), kKey.size(), kJoint); };
  hal::sim::SimFlash flash(kPages);
  factory_program(flash, linked(1, 0));
  Updater u = make(flash);
  Updater::Boot b = u.decide_boot();
  REQUIRE(b.start);
  CHECK(b.slot == 0);
  // The image for slot 0 sent to a board that updates slot 1: refused with the first frame, its
  // body never written, the refusal standing through the end; slot 0 still starts.
  const auto wrong = linked(2, 0);
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(wrong.size()));
  CanFrame out;
  while (u.phase() == BootPhase::kErasing) u.step(out);
  u.receive(data_frame(wrong, 0), out);
  CHECK(u.phase() == BootPhase::kRefused);
  CHECK(u.detail() == static_cast<std::uint8_t>(boot::ImageCheck::kWrongSlot));
  for (std::uint32_t o = protocol::kBootDataBytes; o < wrong.size(); o += protocol::kBootDataBytes) u.receive(data_frame(wrong, o), out);
  std::vector<std::uint8_t> body(3000);
  REQUIRE(flash.read(kLayout.slot_offset[1] + kLayout.body_offset, body.data(), body.size()) == hal::FlashStatus::kOk);
  CHECK(std::all_of(body.begin(), body.end(), [](std::uint8_t x) { return x == 0xFF; }));
  CHECK(command(u, protocol::BootOp::kEnd, crc_of(wrong)).phase == BootPhase::kRefused);
  CHECK(make(flash).decide_boot().info.version == 1u);
  // Classic frames: refused with the frame that completes the link address (bytes 30-34), inside the header.
  Updater c = make(flash);
  c.decide_boot();
  command(c, protocol::BootOp::kBegin, static_cast<std::uint32_t>(wrong.size()));
  while (c.phase() == BootPhase::kErasing) c.step(out);
  std::uint32_t index = 0;
  for (; c.phase() == BootPhase::kReceiving && index < 100; ++index) c.receive(classic_frame(wrong, index), out);
  CHECK(c.detail() == static_cast<std::uint8_t>(boot::ImageCheck::kWrongSlot));
  CHECK(index == 7u);  // frames 0-6: bytes 0-34
  // An image linked for no slot (0: a simulated board's) is refused the same way.
  Updater z = make(flash);
  z.decide_boot();
  CHECK(transfer(z, make_image(3, 3000), crc_of(make_image(3, 3000))) == BootPhase::kRefused);
  CHECK(z.detail() == static_cast<std::uint8_t>(boot::ImageCheck::kWrongSlot));
  // The image for slot 1: verified, started on trial in slot 1.
  Updater r = make(flash);
  r.decide_boot();
  const auto right = linked(4, 1);
  REQUIRE(transfer(r, right, crc_of(right)) == BootPhase::kVerified);
  command(r, protocol::BootOp::kStart);
  b = make(flash).decide_boot();
  CHECK(b.slot == 1);
  CHECK(b.info.version == 4u);
  // A slot holding an image linked for the other slot (put there by a probe) is never started.
  hal::sim::SimFlash probe(kPages);
  factory_program(probe, linked(5, 1));
  b = make(probe).decide_boot();
  CHECK_FALSE(b.start);
  CHECK(b.check == boot::ImageCheck::kWrongSlot);
}

TEST_CASE("updater: the slot check with a body at address 0, and a board without addresses taking any image's link address", "[updater]") {
  const auto make = [](hal::sim::SimFlash& flash, const fw::SlotLayout& l) {
    return Updater(flash, l, boot::HardwareType::kStm32G474, kKey.data(), kKey.size(), kJoint);
  };
  const auto linked = [](std::uint32_t version, std::uint32_t link) { return make_image(version, 3000, kKey, boot::HardwareType::kStm32G474, link); };
  constexpr std::uint32_t kX = 0x0002'0100;
  // A board without an image updates slot 1 first. Slot 1's body at kX, slot 0's at 0, and the other way round.
  for (const bool zero_first : {true, false}) {
    INFO((zero_first ? "slot 0's body at 0" : "slot 1's body at 0"));
    fw::SlotLayout l = kLayout;
    l.body_address[0] = zero_first ? 0 : kX;
    l.body_address[1] = zero_first ? kX : 0;
    const std::uint32_t right = l.body_address[1], wrong = l.body_address[0];
    hal::sim::SimFlash flash(kPages);
    Updater refused = make(flash, l);
    refused.decide_boot();
    const auto w = linked(2, wrong);
    CHECK(transfer(refused, w, crc_of(w)) == BootPhase::kRefused);
    CHECK(refused.detail() == static_cast<std::uint8_t>(boot::ImageCheck::kWrongSlot));
    Updater taken = make(flash, l);
    taken.decide_boot();
    const auto r = linked(3, right);
    CHECK(transfer(taken, r, crc_of(r)) == BootPhase::kVerified);
  }
  // A simulated board's flash has no addresses: an image linked for a real board's slot is taken.
  hal::sim::SimFlash flash(kPages);
  Updater sim = make(flash, kLayout);
  sim.decide_boot();
  const auto g474 = linked(4, 0x0804'0200);
  CHECK(transfer(sim, g474, crc_of(g474)) == BootPhase::kVerified);
}

TEST_CASE("updater: anti-rollback: a confirmed image raises the floor, an older image is refused at its first frame and never started",
          "[updater]") {
  hal::sim::SimFlash flash(kPages);
  const auto v1 = make_image(boot::image_version(0, 3, 0), 3000), v2 = make_image(boot::image_version(0, 4, 0), 3000),
             v2_again = make_image(boot::image_version(0, 4, 0), 2500);
  factory_program(flash, v1);
  {
    Updater u = board(flash);
    REQUIRE(u.decide_boot().slot == 0);
    CHECK(u.record().min_version == 0);  // the factory's image has not confirmed itself yet
    REQUIRE(u.confirm());                // the application confirms: the floor is its version
    CHECK(u.record().min_version == boot::image_version(0, 3, 0));
    REQUIRE(transfer(u, v2, crc_of(v2)) == BootPhase::kVerified);
    REQUIRE(command(u, protocol::BootOp::kStart).phase == BootPhase::kVerified);
  }
  {
    Updater u = board(flash);  // v2 on trial: the floor stays until it confirms
    REQUIRE(u.decide_boot().slot == 1);
    CHECK(u.record().min_version == boot::image_version(0, 3, 0));
    REQUIRE(u.confirm());
    CHECK(u.record().min_version == boot::image_version(0, 4, 0));
    CHECK_FALSE(u.record().trial);
  }
  Updater u = board(flash);
  REQUIRE(u.decide_boot().slot == 1);
  // v1, signed with the robot's key and valid in every other way: refused by name at the frame
  // that carries its version, before its body is written; slot 0 still holds the old v1.
  command(u, protocol::BootOp::kBegin, static_cast<std::uint32_t>(v1.size()));
  CanFrame out;
  while (u.phase() == BootPhase::kErasing) u.step(out);
  u.receive(data_frame(v1, 0), out);
  CHECK(u.phase() == BootPhase::kRefused);
  CHECK(u.detail() == static_cast<std::uint8_t>(boot::ImageCheck::kRollback));
  CHECK(command(u, protocol::BootOp::kEnd, crc_of(v1)).phase == BootPhase::kRefused);
  CHECK(command(u, protocol::BootOp::kStart).phase == BootPhase::kRefused);
  CHECK_FALSE(u.start_requested());
  CHECK(std::string(boot::describe(boot::ImageCheck::kRollback)).find("older") != std::string::npos);
  // The same version again is taken (a re-flash), and so is every newer one.
  CHECK(transfer(u, v2_again, crc_of(v2_again)) == BootPhase::kVerified);
}

TEST_CASE("updater: anti-rollback at boot: an image below the floor is not fallen back to, the board stays in its bootloader",
          "[updater]") {
  hal::sim::SimFlash flash(kPages);
  const auto v1 = make_image(boot::image_version(0, 3, 0), 3000), v2 = make_image(boot::image_version(0, 4, 0), 3000);
  factory_program(flash, v1);
  {
    Updater u = board(flash);
    u.decide_boot();
    REQUIRE(transfer(u, v2, crc_of(v2)) == BootPhase::kVerified);
    REQUIRE(command(u, protocol::BootOp::kStart).phase == BootPhase::kVerified);
  }
  {
    Updater u = board(flash);
    REQUIRE(u.decide_boot().slot == 1);
    REQUIRE(u.confirm());  // floor 0.4.0; slot 0 still holds 0.3.0
  }
  // Slot 1's header lost (its page erased): the only valid image left is older than the floor.
  REQUIRE(flash.erase_page(kLayout.slot_offset[1]) == hal::FlashStatus::kOk);
  Updater u = board(flash);
  const auto b = u.decide_boot();
  CHECK_FALSE(b.start);
  CHECK(u.record().min_version == boot::image_version(0, 4, 0));
  boot::ImageInfo info;  // slot 0's image is valid in every other way: refused for its age alone
  CHECK(boot::check_image(v1.data(), v1.size(), boot::HardwareType::kStm32G474, kKey.data(), kKey.size(), info) == boot::ImageCheck::kOk);
}

TEST_CASE("updater: a boot record of format 2 (before anti-rollback) is still read: its slots stand, its floor is 0", "[updater]") {
  hal::sim::SimFlash flash(kPages);
  factory_program(flash, make_image(1, 3000));
  fw::ConfigStore<hal::sim::SimFlash> records(flash, kLayout.boot_record_offset);
  // Slot 1 active on trial with slot 0 to return to: unlike the empty record's defaults.
  const std::uint8_t old_record[4] = {1, 0, 1, 0};
  REQUIRE(records.save(old_record, sizeof old_record, 2) == hal::FlashStatus::kOk);
  Updater u = board(flash);
  const fw::BootRecord r = u.record();
  CHECK(r.active == 1);
  CHECK(r.previous == 0);
  CHECK(r.trial);
  CHECK(r.min_version == 0);
  // A record of another length in either format is not a boot record: the defaults.
  const std::uint8_t short_record[3] = {1, 0, 1};
  REQUIRE(records.save(short_record, sizeof short_record, 2) == hal::FlashStatus::kOk);
  CHECK(board(flash).record().active == 0);
  REQUIRE(records.save(short_record, sizeof short_record, 3) == hal::FlashStatus::kOk);
  CHECK(board(flash).record().active == 0);
  const std::uint8_t long_v2[8] = {1, 0, 1, 0, 0, 0, 0, 0};
  REQUIRE(records.save(long_v2, sizeof long_v2, 2) == hal::FlashStatus::kOk);
  CHECK(board(flash).record().active == 0);
  const std::uint8_t new_record[8] = {1, 0, 1, 0, 4, 3, 2, 1};  // format 3: the floor 0x01020304
  REQUIRE(records.save(new_record, sizeof new_record, 3) == hal::FlashStatus::kOk);
  CHECK(board(flash).record().active == 1);
  CHECK(board(flash).record().min_version == 0x01020304u);
}

TEST_CASE("updater: anti-rollback: the floor keeps every byte of the version, and a slot without a header raises none", "[updater]") {
  {
    // 1.2.772 confirmed: 1.2.771 (one patch older, the low byte) is refused, 1.2.772 taken.
    hal::sim::SimFlash flash(kPages);
    factory_program(flash, make_image(boot::image_version(1, 2, 772), 2000));
    Updater u = board(flash);
    REQUIRE(u.decide_boot().slot == 0);
    REQUIRE(u.confirm());
    CHECK(u.record().min_version == 0x01020304u);
    Updater again = board(flash);  // the floor as read back from the record
    REQUIRE(again.decide_boot().slot == 0);
    CHECK(again.record().min_version == 0x01020304u);
    const auto older = make_image(boot::image_version(1, 2, 771), 2000), older_major = make_image(boot::image_version(0, 2, 772), 2000);
    CHECK(transfer(again, older, crc_of(older)) == BootPhase::kRefused);
    CHECK(again.detail() == static_cast<std::uint8_t>(boot::ImageCheck::kRollback));
    CHECK(transfer(again, older_major, crc_of(older_major)) == BootPhase::kRefused);
    CHECK(again.detail() == static_cast<std::uint8_t>(boot::ImageCheck::kRollback));
    const auto same = make_image(boot::image_version(1, 2, 772), 1000);
    CHECK(transfer(again, same, crc_of(same)) == BootPhase::kVerified);
  }
  {
    // A board whose running slot holds no image (a simulated board started without one): its
    // confirm raises no floor, and an image of version 0.0.0 is still taken.
    hal::sim::SimFlash flash(kPages);
    Updater u = board(flash);
    REQUIRE(u.confirm());
    CHECK(u.record().min_version == 0);
    const auto zero = make_image(boot::image_version(0, 0, 0), 1000);
    CHECK(transfer(u, zero, crc_of(zero)) == BootPhase::kVerified);
  }
}
