// The bootloader's firmware update (protocol::BootOp, firmware/README.md "Firmware update"): two
// application slots, the image received over CAN (FD or classic boot data) into the slot that is not running, checked
// whole (transfer CRC, hardware, body CRC, the robot's HMAC tag) and only then given its header
// (written last: an interrupted update leaves no valid image there, and the running one stands),
// and a trial boot: the new image must confirm itself, or its second boot returns to the previous
// image. The boot record (active slot, previous slot, trial, the anti-rollback floor) is a
// ConfigStore record on its own two pages, so that a power cut in its save leaves the old record
// or the new one.
//
// Anti-rollback: an image that confirms itself raises the board's floor to its version; an image
// older than the floor is refused (kRollback) at the first frame that carries its version (the
// header is taken once, in order: the header end() verifies is that one), and never started (a slot still holding an older image is not fallen back to). A signed image of
// the same version or newer is taken.
//
// A slot holds the 64-byte image header at its start and the body (the application, vector table
// first) at body_offset, the alignment the processor needs for a relocated vector table. The
// image arrives as boot data frames in order (56 bytes each on FD, 5 on classic CAN); the body's
// bytes fill a double word that is programmed once whole.
//
// Boot commands carry a counter that the status echoes; it is not checked as a stream (each
// flasher run starts its own, and a board in its bootloader may see several): every command is
// checked against the phase instead, so a stray or replayed one cannot start what was not
// verified. A sender repeats a command whose answer it lost with the same counter; the board
// answers such a repeat without doing it again; an old session replayed whole meets the
// anti-rollback floor.
#pragma once

#include <cstddef>
#include <cstdint>

#include "flex/boot/image_header.hpp"
#include "flex/firmware/config_store.hpp"
#include "flex/protocol/codec.hpp"

namespace flex::fw {

struct SlotLayout {
  std::uint32_t slot_offset[2] = {};    // flash offsets of the two application slots (page aligned)
  std::uint32_t slot_bytes = 0;         // each, a whole number of pages
  std::uint32_t body_offset = 256;      // the body's place in a slot; the header at the slot's start
  std::uint32_t boot_record_offset = 0;  // the boot record's two pages
  // Where each slot's body runs (boot::slot_bodies): an image linked elsewhere is refused
  // (kWrongSlot). Both 0: a simulated board's flash, without addresses, takes any image's.
  std::uint32_t body_address[2] = {0, 0};
};

inline constexpr std::uint8_t kNoSlot = 0xFF;

struct BootRecord {
  std::uint8_t active = 0;          // the slot to start
  std::uint8_t previous = kNoSlot;  // where to return when a trial fails
  bool trial = false;               // the active image has not confirmed itself yet
  std::uint8_t trial_boots = 0;     // boots of it while on trial
  std::uint32_t min_version = 0;    // the newest version that confirmed itself: nothing older is taken or started
};

template <hal::Flash F>
class Updater {
 public:
  static constexpr std::uint16_t kBootRecordFormat = 3;  // 2: without min_version (read as 0)
  static constexpr std::uint8_t kTransferCrcDetail = protocol::kBootDetailTransferCrc;
  static constexpr std::uint8_t kOutOfOrderDetail = protocol::kBootDetailOutOfOrder;

  Updater(F& flash, const SlotLayout& layout, boot::HardwareType board, const std::uint8_t* key, std::size_t key_bytes, int joint)
      : flash_(flash), layout_(layout), board_(board), key_(key), key_bytes_(key_bytes), joint_(joint),
        records_(flash, layout.boot_record_offset) {}

  struct Boot {
    bool start = false;  // an image checked valid in `slot`
    int slot = -1;
    bool reverted = false;  // its trial failed: back to the previous image
    boot::ImageCheck check = boot::ImageCheck::kBadMagic;  // the active slot's
    boot::ImageInfo info{};
  };
  // At power-up: the trial's count, a revert, the image to start (the active slot's, or the other
  // one if the active is not valid), or none (stay in the bootloader).
  Boot decide_boot() {
    BootRecord r = record();
    Boot b;
    if (r.trial && r.trial_boots >= 1 && r.previous != kNoSlot) {  // booted once and never confirmed
      r = {r.previous, kNoSlot, false, 0, r.min_version};
      b.reverted = true;
      save(r);
    } else if (r.trial) {
      r.trial_boots = static_cast<std::uint8_t>(r.trial_boots + 1);
      save(r);
    }
    b.check = check_start(r.active, r.min_version, b.info);
    if (b.check == boot::ImageCheck::kOk) {
      b.start = true;
      b.slot = r.active;
    } else if (check_start(1 - r.active, r.min_version, b.info) == boot::ImageCheck::kOk) {
      b.start = true;
      b.slot = 1 - r.active;
      save({static_cast<std::uint8_t>(b.slot), kNoSlot, false, 0, r.min_version});
    }
    return b;
  }

  // The running image confirms itself (healthy after its start): the trial ends. False: the
  // record could not be saved.
  // The floor rises to the running image's version (read from its header: the bootloader
  // checked the image whole before it started it).
  bool confirm() {
    BootRecord r = record();
    const std::uint32_t version = slot_version(r.active);
    if (!r.trial && version <= r.min_version) return true;
    r.trial = false;
    r.trial_boots = 0;
    if (version > r.min_version) r.min_version = version;
    return save(r);
  }

  BootRecord record() const {
    std::uint8_t bytes[8];
    const auto l = records_.load(bytes, sizeof bytes);
    const bool v2 = l.format == 2 && l.bytes == 4, v3 = l.format == kBootRecordFormat && l.bytes == 8;
    if (!l.found || !(v2 || v3) || bytes[0] > 1 || (bytes[1] > 1 && bytes[1] != kNoSlot)) return {};
    return {bytes[0], bytes[1], bytes[2] != 0, bytes[3], v3 ? protocol::load_le32(bytes + 4) : 0u};
  }

  // A frame of the update: a boot command for this joint (answered with a status into out: true)
  // or boot data (no answer).
  bool receive(const protocol::CanFrame& f, protocol::CanFrame& out) {
    if (f.id == protocol::kBootDataLayout.base_id) {
      protocol::BootDataMsg d;
      if (protocol::decode_boot_data(f, d) != protocol::DecodeStatus::kOk) {
        ++rejected_;
        return false;
      }
      take(d.offset, d.data, protocol::kBootDataBytes);
      return false;
    }
    if (f.id == protocol::kBootDataClassicLayout.base_id) {
      protocol::BootDataClassicMsg d;
      if (protocol::decode_boot_data_classic(f, d) != protocol::DecodeStatus::kOk) {
        ++rejected_;
        return false;
      }
      take(std::uint32_t{d.index} * protocol::kBootDataClassicBytes, d.data, protocol::kBootDataClassicBytes);
      return false;
    }
    protocol::BootCommandMsg c;
    if (f.id != protocol::frame_id(protocol::kBootCommandLayout, joint_)) return false;
    if (protocol::decode_boot_command(f, joint_, c) != protocol::DecodeStatus::kOk) {
      ++rejected_;
      return false;
    }
    command(c);
    out = status(c.counter);
    return true;
  }

  // One flash operation of an erase under way; true with a status into out when it ended.
  bool step(protocol::CanFrame& out) {
    if (phase_ != protocol::BootPhase::kErasing) return false;
    const hal::FlashStatus s = flash_.erase_page(target_offset() + erased_);
    erased_ += flash_.page_bytes();
    if (s != hal::FlashStatus::kOk) {
      fail(static_cast<std::uint8_t>(s));
    } else if (erased_ < layout_.slot_bytes) {
      return false;
    } else {
      phase_ = protocol::BootPhase::kReceiving;
    }
    out = status(last_counter_);
    return true;
  }

  bool start_requested() const { return start_requested_; }  // the platform resets into the new image
  protocol::BootPhase phase() const { return phase_; }
  std::uint8_t detail() const { return detail_; }
  std::uint32_t received() const { return received_; }
  std::uint32_t rejected() const { return rejected_; }  // frames that failed their decoding (CRC, length)
  std::uint32_t skipped() const { return skipped_; }    // boot data at an offset this board did not expect
  int target_slot() const { return target_; }
  // The largest image a slot takes.
  std::uint32_t capacity_bytes() const { return static_cast<std::uint32_t>(boot::kImageHeaderBytes) + layout_.slot_bytes - layout_.body_offset; }

 private:
  // An image as it lies in a slot: the header from the slot's start (or from RAM while it is not
  // written yet), the body from body_offset.
  class SlotSource final : public boot::ImageSource {
   public:
    SlotSource(const F& flash, std::uint32_t slot, std::uint32_t body_offset, const std::uint8_t* header)
        : flash_(flash), slot_(slot), body_offset_(body_offset), header_(header) {}
    bool read(std::size_t offset, std::uint8_t* out, std::size_t n) const override {
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t o = offset + i;
        if (o < boot::kImageHeaderBytes && header_ != nullptr) {
          out[i] = header_[o];
          continue;
        }
        const std::size_t at = o < boot::kImageHeaderBytes ? slot_ + o : slot_ + body_offset_ + (o - boot::kImageHeaderBytes);
        if (flash_.read(static_cast<std::uint32_t>(at), out + i, 1) != hal::FlashStatus::kOk) return false;
      }
      return true;
    }

   private:
    const F& flash_;
    std::uint32_t slot_, body_offset_;
    const std::uint8_t* header_;
  };

  boot::ImageCheck check_slot(int slot, boot::ImageInfo& info) const {
    const SlotSource source(flash_, layout_.slot_offset[slot], layout_.body_offset, nullptr);
    const boot::ImageCheck c = boot::check_image(source, capacity_bytes(), board_, key_, key_bytes_, info);
    return c == boot::ImageCheck::kOk && !runs_in(slot, info.link_address) ? boot::ImageCheck::kWrongSlot : c;
  }
  // check_slot, and an image older than the floor is not started.
  boot::ImageCheck check_start(int slot, std::uint32_t min_version, boot::ImageInfo& info) const {
    const boot::ImageCheck c = check_slot(slot, info);
    return c == boot::ImageCheck::kOk && info.version < min_version ? boot::ImageCheck::kRollback : c;
  }
  // The version in a slot's header (0: no header there, or none readable: a board started
  // without an image in its slot, as a simulated one, raises no floor).
  std::uint32_t slot_version(int slot) const {
    std::uint8_t h[kVersionAt + 4];
    if (flash_.read(layout_.slot_offset[slot], h, sizeof h) != hal::FlashStatus::kOk) return 0;
    return protocol::load_le32(h) == boot::kImageMagic ? protocol::load_le32(h + kVersionAt) : 0;
  }
  static constexpr std::uint32_t kVersionAt = 12;  // image_header.hpp: the version at bytes 12-15
  bool runs_in(int slot, std::uint32_t link_address) const {
    const bool addressed = layout_.body_address[0] != 0 || layout_.body_address[1] != 0;
    return !addressed || link_address == layout_.body_address[slot];
  }

  bool save(const BootRecord& r) {
    std::uint8_t bytes[8] = {r.active, r.previous, static_cast<std::uint8_t>(r.trial ? 1 : 0), r.trial_boots};
    for (int i = 0; i < 4; ++i) bytes[4 + i] = static_cast<std::uint8_t>(r.min_version >> (8 * i));
    return records_.save(bytes, sizeof bytes, kBootRecordFormat) == hal::FlashStatus::kOk;
  }

  std::uint32_t target_offset() const { return layout_.slot_offset[target_]; }

  void fail(std::uint8_t detail) {
    phase_ = protocol::BootPhase::kFailed;
    detail_ = detail;
  }

  void command(const protocol::BootCommandMsg& c) {
    using protocol::BootOp;
    using protocol::BootPhase;
    // The same command again (op, value and counter: a sender repeats one whose answer it lost)
    // is answered with where the board stands and not done again: a repeated begin would
    // interrupt the erase it started, a repeated end would find the image verified already.
    const bool repeat = have_last_ && c.op == last_op_ && c.value == last_value_ && c.counter == last_counter_;
    have_last_ = true;
    last_op_ = c.op;
    last_value_ = c.value;
    last_counter_ = c.counter;
    if (repeat) return;
    switch (c.op) {
      case BootOp::kStatus: return;
      case BootOp::kAbort:  // the slot keeps no header: nothing of it can start
        phase_ = BootPhase::kIdle;
        detail_ = 0;
        return;
      case BootOp::kBegin: {
        if (phase_ == BootPhase::kErasing || phase_ == BootPhase::kReceiving) return fail(kOutOfOrderDetail);
        if (c.value < boot::kImageHeaderBytes || c.value > capacity_bytes()) {
          phase_ = BootPhase::kRefused;
          detail_ = static_cast<std::uint8_t>(boot::ImageCheck::kTruncated);
          return;
        }
        const BootRecord running = record();
        target_ = 1 - running.active;  // never the slot that runs (or would run)
        min_version_ = running.min_version;
        size_ = c.value;
        received_ = erased_ = 0;
        pending_ = ~std::uint64_t{0};
        crc_ = protocol::Crc32P4{};
        for (std::uint8_t& b : header_) b = 0xFF;
        detail_ = 0;
        phase_ = BootPhase::kErasing;
        return;
      }
      case BootOp::kEnd:
        if (phase_ == BootPhase::kRefused) return;  // the refusal stands, with its reason
        return end(c.value);
      case BootOp::kStart: {
        if (phase_ == BootPhase::kRefused) return;  // nothing starts; the refusal's reason stays the answer
        if (phase_ != BootPhase::kVerified) return fail(kOutOfOrderDetail);
        const BootRecord now = record();
        // A start repeated (its answer lost) keeps the record: the previous image stays the one to return to.
        const bool recorded = now.active == target_ && now.trial && now.trial_boots == 0;
        if (!recorded && !save({static_cast<std::uint8_t>(target_), now.active, true, 0, now.min_version})) {
          return fail(static_cast<std::uint8_t>(hal::FlashStatus::kPowerLost));
        }
        start_requested_ = true;
        return;
      }
    }
  }

  // The frame's bytes at offset, if it is the next the board expects. The header's 64 bytes are
  // kept in RAM; the body's go into a double word that is programmed when it is whole (or at the
  // image's end), so that frames of any size (56 bytes on FD, 5 on classic) fill the flash in order.
  void take(std::uint32_t offset, const std::uint8_t* data, std::uint32_t frame_bytes) {
    if (phase_ != protocol::BootPhase::kReceiving) return;
    if (offset != received_ || offset >= size_) {
      ++skipped_;  // another board's retransmission, or one this board missed a frame before
      return;
    }
    const std::uint32_t n = size_ - offset < frame_bytes ? size_ - offset : frame_bytes;
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t o = offset + i;
      if (o < boot::kImageHeaderBytes) {
        header_[o] = data[i];
        continue;
      }
      const std::uint32_t body = o - static_cast<std::uint32_t>(boot::kImageHeaderBytes);
      const std::uint32_t at = body % hal::kFlashDoubleWordBytes;
      pending_ &= ~(std::uint64_t{0xFF} << (8 * at));
      pending_ |= std::uint64_t{data[i]} << (8 * at);
      if (at + 1 < hal::kFlashDoubleWordBytes && o + 1 < size_) continue;
      const std::uint64_t w = pending_;
      pending_ = ~std::uint64_t{0};
      if (w == ~std::uint64_t{0}) continue;  // all ones: the erased word holds it
      const hal::FlashStatus s = flash_.program(target_offset() + layout_.body_offset + (body - at), w);
      if (s != hal::FlashStatus::kOk) return fail(static_cast<std::uint8_t>(s));
    }
    crc_.add(data, n);
    const bool header_begun = received_ < kLinkAddressEnd && received_ + n >= kLinkAddressEnd;
    received_ += n;
    // The link address as soon as it arrived (an image's first frame): an image for the other
    // slot is refused before its body is written, not at its end.
    if (header_begun && protocol::load_le32(header_) == boot::kImageMagic) {
      if (!runs_in(target_, protocol::load_le32(header_ + 28))) {
        phase_ = protocol::BootPhase::kRefused;
        detail_ = static_cast<std::uint8_t>(boot::ImageCheck::kWrongSlot);
      } else if (protocol::load_le32(header_ + kVersionAt) < min_version_) {  // refused before its body is written
        phase_ = protocol::BootPhase::kRefused;
        detail_ = static_cast<std::uint8_t>(boot::ImageCheck::kRollback);
      }
    }
  }
  static constexpr std::uint32_t kLinkAddressEnd = 32;  // image_header.hpp: the link address at bytes 28-31

  void end(std::uint32_t transfer_crc) {
    using protocol::BootPhase;
    if (phase_ != BootPhase::kReceiving || received_ != size_) return fail(kOutOfOrderDetail);
    if (crc_.value() != transfer_crc) {
      phase_ = BootPhase::kRefused;
      detail_ = kTransferCrcDetail;
      return;
    }
    const SlotSource source(flash_, target_offset(), layout_.body_offset, header_);
    boot::ImageInfo info;
    // The link address was checked with the first frame (take): an image here is for this slot.
    // The version was checked with the first frame too (take): the header is taken once, in order.
    const boot::ImageCheck check = boot::check_image(source, size_, board_, key_, key_bytes_, info);
    if (check != boot::ImageCheck::kOk) {
      phase_ = BootPhase::kRefused;
      detail_ = static_cast<std::uint8_t>(check);
      return;
    }
    // The header last: from here the slot holds a valid image.
    for (std::uint32_t o = 0; o < boot::kImageHeaderBytes; o += hal::kFlashDoubleWordBytes) {
      std::uint64_t w = 0;
      for (std::uint32_t b = 0; b < hal::kFlashDoubleWordBytes; ++b) w |= std::uint64_t{header_[o + b]} << (8 * b);
      const hal::FlashStatus s = flash_.program(target_offset() + o, w);
      if (s != hal::FlashStatus::kOk) return fail(static_cast<std::uint8_t>(s));
    }
    phase_ = BootPhase::kVerified;
    detail_ = 0;  // verified: no reason to give
  }

  protocol::CanFrame status(std::uint8_t counter) const {
    return protocol::encode_boot_status({phase_, detail_, received_, counter}, joint_);
  }

  F& flash_;
  SlotLayout layout_;
  boot::HardwareType board_;
  const std::uint8_t* key_;
  std::size_t key_bytes_;
  int joint_;
  ConfigStore<F> records_;
  protocol::BootPhase phase_ = protocol::BootPhase::kIdle;
  std::uint8_t detail_ = 0, last_counter_ = 0;
  protocol::BootOp last_op_ = protocol::BootOp::kStatus;
  std::uint32_t last_value_ = 0;
  bool have_last_ = false;
  int target_ = 1;
  std::uint32_t min_version_ = 0;  // the boot record's floor, at the session's begin
  std::uint32_t size_ = 0, received_ = 0, erased_ = 0, rejected_ = 0, skipped_ = 0;
  protocol::Crc32P4 crc_{};
  std::uint64_t pending_ = ~std::uint64_t{0};  // the body's double word being filled
  std::uint8_t header_[boot::kImageHeaderBytes] = {};
  bool start_requested_ = false;
};

}  // namespace flex::fw
