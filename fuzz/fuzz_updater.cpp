// Fuzz target: the bootloader's frame handling (fw::Updater) and the image header parser
// (boot::check_image). The input is a program of operations on one board's bootloader over the
// G4 flash model (two 4-page slots): boot commands with fuzzed values and counters, the next
// frame of a valid signed image (possibly with a byte changed), a raw frame decoded as the bus
// would deliver it, erase steps, power cuts armed at a fuzzed flash operation, and power-ups
// (decide_boot, sometimes confirm). Properties besides "no crash, no UB": the bootloader only
// ever starts an image that passes check_image with the robot's key, and it is one of the
// harness's signed images (nothing else carries the key's tag); an image that was verified and
// started (its boot record saved) is the one the next power-up starts, whatever power cuts and
// updates came after; the phase and the received count stay within bounds. The rest of the input, whole, also goes to check_image as an image.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>

#include "flex/firmware/updater.hpp"
#include "flex/hal/sim/sim_flash.hpp"

using namespace flex;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

constexpr std::uint8_t kKey[32] = {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0xAA, 0xBB,
                                   0xCC, 0xDD, 0xEE, 0xF0, 0x01, 0x12, 0x23, 0x34, 0x45, 0x56, 0x67,
                                   0x78, 0x89, 0x9A, 0xAB, 0xBC, 0xCD, 0xDE, 0xEF, 0xF1, 0x02};
constexpr std::uint32_t kPage = 2048, kSlotPages = 4;
constexpr int kImages = 2;
constexpr std::size_t kBody[kImages] = {300, 1000};

struct Image {
  std::uint8_t bytes[boot::kImageHeaderBytes + 1000] = {};
  std::size_t size = 0;
  std::uint32_t crc = 0;
};

// Two signed images (versions 1 and 2) for this board, made once.
const Image& image(int k) {
  static Image images[kImages];
  static bool made = false;
  if (!made) {
    for (int i = 0; i < kImages; ++i) {
      Image& m = images[i];
      m.size = boot::kImageHeaderBytes + kBody[i];
      for (std::size_t b = boot::kImageHeaderBytes; b < m.size; ++b) m.bytes[b] = static_cast<std::uint8_t>(b * 7 + i);
      std::uint8_t header[boot::kImageHeaderBytes];
      boot::write_image_header({boot::HardwareType::kStm32G474, static_cast<std::uint32_t>(i + 1), 0, static_cast<std::uint32_t>(kBody[i]), 0},
                               m.bytes + boot::kImageHeaderBytes, kKey, sizeof kKey, header);
      for (std::size_t b = 0; b < boot::kImageHeaderBytes; ++b) m.bytes[b] = header[b];
      protocol::Crc32P4 c;
      c.add(m.bytes, m.size);
      m.crc = c.value();
    }
    made = true;
  }
  return images[k];
}

fw::SlotLayout layout() {
  fw::SlotLayout l;
  l.slot_bytes = kSlotPages * kPage;
  l.slot_offset[0] = 0;
  l.slot_offset[1] = l.slot_bytes;
  l.boot_record_offset = 2 * l.slot_bytes;
  return l;
}

constexpr int kLengths[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using Updater = fw::Updater<hal::sim::SimFlash>;
  hal::sim::SimFlash flash(2 * kSlotPages + 2);
  std::optional<Updater> u;
  u.emplace(flash, layout(), boot::HardwareType::kStm32G474, kKey, sizeof kKey, 3);
  int sending = 0;                  // the image the harness's data frames come from
  int verified_version = 0;         // the image the last verification passed
  int started_version = 0;          // the image verified and started (its record saved): the next boot's
  std::uint8_t counter = 0;
  protocol::CanFrame out;
  const auto boot_up = [&](bool confirm) {
    verified_version = 0;
    Updater::Boot b;
    do {  // a power cut in the boot's own record save resets the board: it boots again
      flash.power_on();
      u.emplace(flash, layout(), boot::HardwareType::kStm32G474, kKey, sizeof kKey, 3);
      b = u->decide_boot();
    } while (!flash.powered());
    if (b.start) {
      // Only an image with this robot's tag starts (checked here from the flash's bytes), and only
      // one of the harness's.
      static std::uint8_t slot[boot::kImageHeaderBytes + kSlotPages * kPage];
      const std::uint32_t at = layout().slot_offset[b.slot];
      require(flash.read(at, slot, boot::kImageHeaderBytes) == hal::FlashStatus::kOk);
      const std::size_t body = u->capacity_bytes() - boot::kImageHeaderBytes;
      require(flash.read(at + layout().body_offset, slot + boot::kImageHeaderBytes, body) == hal::FlashStatus::kOk);
      boot::ImageInfo info;
      require(boot::check_image(slot, boot::kImageHeaderBytes + body, boot::HardwareType::kStm32G474, kKey, sizeof kKey, info) ==
              boot::ImageCheck::kOk);
      require(b.info.version == 1 || b.info.version == 2);
      require(b.info.body_bytes == kBody[b.info.version - 1]);
      // A start with its record saved is what the next power-up starts, whatever came after it.
      if (started_version != 0) require(static_cast<int>(b.info.version) == started_version);
    } else {
      require(started_version == 0);
    }
    started_version = 0;
    if (confirm) u->confirm();
  };
  std::size_t pos = 0;
  while (pos + 2 <= size) {
    const std::uint8_t op = data[pos], arg = data[pos + 1];
    pos += 2;
    switch (op % 9) {
      case 0: {  // begin: an image's size, or a fuzzed one
        sending = arg & 1;
        const std::uint32_t value = (arg & 2) != 0 ? static_cast<std::uint32_t>(image(sending).size) : static_cast<std::uint32_t>(arg) * 97u;
        require(u->receive(protocol::encode_boot_command({protocol::BootOp::kBegin, value, counter++}, 3), out));
        break;
      }
      case 1: {  // the next frame of the image being sent, a byte possibly changed
        protocol::BootDataMsg d;
        d.offset = u->received() - u->received() % protocol::kBootDataBytes;
        if ((arg & 0xC0) == 0x40) d.offset += protocol::kBootDataBytes;  // one ahead: skipped
        const Image& m = image(sending);
        for (int i = 0; i < protocol::kBootDataBytes; ++i) d.data[i] = d.offset + i < m.size ? m.bytes[d.offset + i] : 0xFF;
        if ((arg & 0xC0) == 0x80) d.data[arg % protocol::kBootDataBytes] ^= 0x01;
        require(!u->receive(protocol::encode_boot_data(d), out));
        break;
      }
      case 2: {  // end: the image's transfer CRC, or another
        const std::uint32_t crc = (arg & 1) != 0 ? image(sending).crc : arg;
        require(u->receive(protocol::encode_boot_command({protocol::BootOp::kEnd, crc, counter++}, 3), out));
        if (u->phase() == protocol::BootPhase::kVerified) verified_version = sending + 1;
        break;
      }
      case 3: {  // start; with power kept the next boot starts what was verified
        const bool verified = u->phase() == protocol::BootPhase::kVerified;
        require(u->receive(protocol::encode_boot_command({protocol::BootOp::kStart, 0, counter++}, 3), out));
        if (verified && u->phase() == protocol::BootPhase::kVerified && u->start_requested()) started_version = verified_version;
        break;
      }
      case 4: {  // a raw frame off the bus: id among the boot frames' and others, payload from the input
        protocol::CanFrame f;
        static constexpr std::uint32_t kIds[] = {protocol::kBootDataLayout.base_id, 0x6C3, 0x6C4, 0x663, 0x003, 0x100};
        f.id = kIds[arg % 6];
        f.fd = (arg & 0x40) != 0;
        const int len = kLengths[(arg >> 2) & 15u];
        const int n = f.fd || len <= 8 ? len : 8;
        f.len = static_cast<std::uint8_t>(n);
        for (std::size_t i = 0; i < sizeof f.data && static_cast<int>(i) < n; ++i) f.data[i] = pos < size ? data[pos++] : 0;
        u->receive(f, out);
        break;
      }
      case 5:  // erase steps
        for (int i = 0; i <= arg % 8; ++i) u->step(out);
        break;
      case 6:  // a power cut at a flash operation soon
        flash.cut_power_at(arg % 16, (arg & 0x10) != 0 ? hal::sim::SimFlash::CutMode::kMixed : hal::sim::SimFlash::CutMode::kUnreadable);
        break;
      case 7:  // a power-up
        boot_up((arg & 1) != 0);
        break;
      case 8:  // abort or status, with a fuzzed value
        require(u->receive(protocol::encode_boot_command({(arg & 1) != 0 ? protocol::BootOp::kAbort : protocol::BootOp::kStatus,
                                                          static_cast<std::uint32_t>(arg) << 8, counter++}, 3), out));
        break;
    }
    require(u->received() <= u->capacity_bytes());
    require(static_cast<int>(u->phase()) <= static_cast<int>(protocol::BootPhase::kFailed));
  }
  boot_up(false);
  // The whole input as an image: the parser reads every header field, never beyond the input.
  boot::ImageInfo info;
  const boot::ImageCheck c = boot::check_image(data, size, boot::HardwareType::kStm32G474, kKey, sizeof kKey, info);
  if (c == boot::ImageCheck::kOk) require(info.body_bytes + boot::kImageHeaderBytes <= size);
  return 0;
}
