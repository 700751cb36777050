// A joint-board application image as the bootloader accepts it: a 64-byte header, then the body
// (the application linked to run right after the header: its vector table first). All fields
// little-endian:
//   0  magic "FJIM" (u32)           16  body bytes (u32)
//   4  header format (u16) = 1      20  body CRC-32P4 (u32; protocol/crc.hpp): a transfer check
//   6  header bytes (u16) = 64      24  build id (u32; the commit, as the identity reports it)
//   8  hardware type (u32)          28  link address (u32): where the body is linked to run, its
//                                       vector table (a slot's body, slot_addresses.hpp); 0: a
//                                       simulated board's image (its flash has no addresses)
//  12  version (u32: major << 24 | minor << 16 | patch)
//  32  tag: HMAC-SHA256 with the robot's key over bytes 0-31 and the body (32 bytes); all zero in
//      an unsigned image
// The bootloader programs the header last (an interrupted update leaves no valid header: the
// bootloader stays in control) and starts an image only if check_image() says kOk.
#pragma once

#include <cstddef>
#include <cstdint>

#include "flex/boot/sha256.hpp"

namespace flex::boot {

inline constexpr std::uint32_t kImageMagic = 0x4D494A46u;  // "FJIM"
inline constexpr std::uint16_t kImageHeaderFormat = 1;
inline constexpr std::size_t kImageHeaderBytes = 64;
inline constexpr std::size_t kImageTagOffset = 32;

// The boards an image can be built for (the identity's hardware type).
// kVirtual: a board simulated on the host (flexctl virtual-robot, the simulator); no image is built for it.
enum class HardwareType : std::uint32_t { kNone = 0, kMps2An386 = 1, kStm32G474 = 2, kVirtual = 3 };

struct ImageInfo {
  HardwareType hardware = HardwareType::kNone;
  std::uint32_t version = 0;  // major << 24 | minor << 16 | patch
  std::uint32_t build_id = 0;
  std::uint32_t body_bytes = 0;
  std::uint32_t body_crc = 0;
  std::uint32_t link_address = 0;
};

constexpr std::uint32_t image_version(std::uint32_t major, std::uint32_t minor, std::uint32_t patch) {
  return major << 24 | (minor & 0xFFu) << 16 | (patch & 0xFFFFu);
}

enum class ImageCheck : std::uint8_t {
  kOk,
  kTruncated,      // shorter than its header, or than the body its header announces
  kBadMagic,       // not an image (no header)
  kBadFormat,      // a header format or size this bootloader does not know
  kWrongHardware,  // built for another board
  kBadCrc,         // the body is not what the header says (a transfer error)
  kUnsigned,       // no tag
  kBadTag,         // the tag does not verify with this robot's key
  kUnreadable,     // the image could not be read back (a flash error in its slot)
  kWrongSlot,      // linked to run from the other slot (or from none): it would jump into the wrong code
  kRollback,       // older than the newest image this board confirmed (anti-rollback)
};
const char* describe(ImageCheck c);  // a fixed English sentence

// Writes the header for `body` into header[0..64): the fields, the body's CRC, and the tag (with
// key; key_bytes 0: an unsigned image, tag all zero).
void write_image_header(const ImageInfo& info, const std::uint8_t* body, const std::uint8_t* key, std::size_t key_bytes,
                        std::uint8_t (&header)[kImageHeaderBytes]);

// Where an image's bytes are read from (a slot in flash, read back a chunk at a time): n bytes at
// offset from the image's start into out; false when they cannot be read.
class ImageSource {
 public:
  virtual bool read(std::size_t offset, std::uint8_t* out, std::size_t n) const = 0;

 protected:
  ~ImageSource() = default;
};

// The checks, in this order, of an image (header and body) of `bytes` bytes; info filled when the
// header is readable (kBadFormat and later).
ImageCheck check_image(const ImageSource& image, std::size_t bytes, HardwareType board, const std::uint8_t* key,
                       std::size_t key_bytes, ImageInfo& info);
ImageCheck check_image(const std::uint8_t* image, std::size_t bytes, HardwareType board, const std::uint8_t* key,
                       std::size_t key_bytes, ImageInfo& info);

}  // namespace flex::boot
