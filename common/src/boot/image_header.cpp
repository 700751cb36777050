#include "flex/boot/image_header.hpp"

#include "flex/protocol/crc.hpp"

namespace flex::boot {

namespace {

void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t get32(const std::uint8_t* p) { return protocol::load_le32(p); }

std::uint32_t body_crc(const std::uint8_t* body, std::size_t bytes) {
  protocol::Crc32P4 crc;
  crc.add(body, bytes);
  return crc.value();
}

Digest tag_of(const std::uint8_t* header, const std::uint8_t* body, std::size_t body_bytes, const std::uint8_t* key,
              std::size_t key_bytes) {
  HmacSha256 h(key, key_bytes);
  h.add(header, kImageTagOffset);
  h.add(body, body_bytes);
  return h.finish();
}

class MemorySource final : public ImageSource {
 public:
  explicit MemorySource(const std::uint8_t* image) : image_(image) {}
  bool read(std::size_t offset, std::uint8_t* out, std::size_t n) const override {
    for (std::size_t i = 0; i < n; ++i) out[i] = image_[offset + i];
    return true;
  }

 private:
  const std::uint8_t* image_;
};

// The body through a bounded buffer into both the CRC and the HMAC (no copy of the image).
bool body_digests(const ImageSource& image, std::size_t body_bytes, const std::uint8_t* header, const std::uint8_t* key,
                  std::size_t key_bytes, std::uint32_t& crc_out, Digest& tag_out) {
  protocol::Crc32P4 crc;
  HmacSha256 h(key, key_bytes);
  h.add(header, kImageTagOffset);
  std::uint8_t chunk[64];
  for (std::size_t done = 0; done < body_bytes;) {
    const std::size_t n = body_bytes - done < sizeof chunk ? body_bytes - done : sizeof chunk;
    if (!image.read(kImageHeaderBytes + done, chunk, n)) return false;
    crc.add(chunk, n);
    h.add(chunk, n);
    done += n;
  }
  crc_out = crc.value();
  tag_out = h.finish();
  return true;
}

}  // namespace

const char* describe(ImageCheck c) {
  switch (c) {
    case ImageCheck::kOk: return "the image is valid";
    case ImageCheck::kTruncated: return "the image is truncated (shorter than its header says)";
    case ImageCheck::kBadMagic: return "not a joint-board image (no image header)";
    case ImageCheck::kBadFormat: return "an image header format this bootloader does not know";
    case ImageCheck::kWrongHardware: return "the image is built for another board";
    case ImageCheck::kBadCrc: return "the image's body does not match its CRC (corrupted)";
    case ImageCheck::kUnsigned: return "the image is not signed";
    case ImageCheck::kBadTag: return "the image's signature does not verify with this robot's key";
    case ImageCheck::kUnreadable: return "the image cannot be read back from the flash";
    case ImageCheck::kWrongSlot:
      return "the image is linked for another slot than the one this board updates (sign the image built for that slot)";
    case ImageCheck::kRollback:
      return "the image is older than the newest firmware this board confirmed (downgrades are refused)";
  }
  return "unknown image check";
}

void write_image_header(const ImageInfo& info, const std::uint8_t* body, const std::uint8_t* key, std::size_t key_bytes,
                        std::uint8_t (&header)[kImageHeaderBytes]) {
  for (std::uint8_t& b : header) b = 0;
  put32(header, kImageMagic);
  header[4] = static_cast<std::uint8_t>(kImageHeaderFormat);
  header[5] = static_cast<std::uint8_t>(kImageHeaderFormat >> 8);
  header[6] = static_cast<std::uint8_t>(kImageHeaderBytes);
  header[7] = static_cast<std::uint8_t>(kImageHeaderBytes >> 8);
  put32(header + 8, static_cast<std::uint32_t>(info.hardware));
  put32(header + 12, info.version);
  put32(header + 16, info.body_bytes);
  put32(header + 20, body_crc(body, info.body_bytes));
  put32(header + 24, info.build_id);
  put32(header + 28, info.link_address);
  if (key_bytes == 0) return;  // unsigned: the tag stays zero
  const Digest tag = tag_of(header, body, info.body_bytes, key, key_bytes);
  for (std::size_t i = 0; i < kSha256Bytes; ++i) header[kImageTagOffset + i] = tag.bytes[i];
}

ImageCheck check_image(const std::uint8_t* image, std::size_t bytes, HardwareType board, const std::uint8_t* key,
                       std::size_t key_bytes, ImageInfo& info) {
  return check_image(MemorySource(image), bytes, board, key, key_bytes, info);
}

ImageCheck check_image(const ImageSource& source, std::size_t bytes, HardwareType board, const std::uint8_t* key,
                       std::size_t key_bytes, ImageInfo& info) {
  if (bytes < 4) return ImageCheck::kTruncated;
  std::uint8_t image[kImageHeaderBytes];
  if (!source.read(0, image, 4)) return ImageCheck::kUnreadable;
  if (get32(image) != kImageMagic) return ImageCheck::kBadMagic;
  if (bytes < kImageHeaderBytes) return ImageCheck::kTruncated;
  if (!source.read(0, image, kImageHeaderBytes)) return ImageCheck::kUnreadable;
  const std::uint16_t format = static_cast<std::uint16_t>(image[4] | image[5] << 8);
  const std::uint16_t header_bytes = static_cast<std::uint16_t>(image[6] | image[7] << 8);
  info.hardware = static_cast<HardwareType>(get32(image + 8));
  info.version = get32(image + 12);
  info.body_bytes = get32(image + 16);
  info.body_crc = get32(image + 20);
  info.build_id = get32(image + 24);
  info.link_address = get32(image + 28);
  if (format != kImageHeaderFormat || header_bytes != kImageHeaderBytes) return ImageCheck::kBadFormat;
  if (info.hardware != board) return ImageCheck::kWrongHardware;
  if (info.body_bytes > bytes - kImageHeaderBytes) return ImageCheck::kTruncated;
  std::uint32_t crc = 0;
  Digest computed;
  if (!body_digests(source, info.body_bytes, image, key, key_bytes, crc, computed)) return ImageCheck::kUnreadable;
  if (crc != info.body_crc) return ImageCheck::kBadCrc;
  Digest stored;
  bool any = false;
  for (std::size_t i = 0; i < kSha256Bytes; ++i) {
    stored.bytes[i] = image[kImageTagOffset + i];
    any = any || stored.bytes[i] != 0;
  }
  if (!any) return ImageCheck::kUnsigned;
  if (key_bytes == 0 || !equal_in_constant_time(stored, computed)) return ImageCheck::kBadTag;
  return ImageCheck::kOk;
}

}  // namespace flex::boot
