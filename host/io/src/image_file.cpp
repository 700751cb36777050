#include "flex/io/image_file.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <iterator>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "flex/boot/slot_addresses.hpp"
#include "flex/io/atomic_file.hpp"
#include "flex/io/input_error.hpp"
#include "flex/protocol/crc.hpp"  // load_le32
#include "flex/protocol/messages.hpp"  // kMaxJoints

namespace flex::io {

namespace {

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot be read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::vector<std::uint8_t> read_key_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot be read (a key file: the robot's key as hex on one line)");
  std::string line, digits;
  int number = 0, key_line = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string code = line.substr(0, line.find('#'));
    std::string here;
    for (char c : code) {
      if (c == ' ' || c == '\t' || c == '\r') continue;
      if (hex_digit(c) < 0) throw InputError(path, number, std::string("not a hex digit: '") + c + "'");
      here += c;
    }
    if (here.empty()) continue;
    if (key_line != 0) throw InputError(path, number, "a second key line (the key is one line of hex)");
    key_line = number;
    digits = here;
  }
  if (digits.empty()) throw InputError(path + ": holds no key (the robot's key as hex on one line)");
  if (digits.size() % 2 != 0) throw InputError(path, key_line, "an odd number of hex digits");
  const std::size_t bytes = digits.size() / 2;
  if (bytes < 16 || bytes > 64) {
    throw InputError(path, key_line, "a key of " + std::to_string(bytes) + " bytes: 16 to 64 are accepted (32 recommended)");
  }
  std::vector<std::uint8_t> key(bytes);
  for (std::size_t i = 0; i < bytes; ++i) key[i] = static_cast<std::uint8_t>(hex_digit(digits[2 * i]) << 4 | hex_digit(digits[2 * i + 1]));
  return key;
}

void make_key_file(const std::string& path) {
  std::ifstream random("/dev/urandom", std::ios::binary);
  std::uint8_t key[32];
  if (!random.read(reinterpret_cast<char*>(key), sizeof key)) throw InputError("/dev/urandom: cannot be read");
  std::ostringstream text;
  text << "# flexjoint robot key (HMAC-SHA256 of firmware images): keep it secret\n";
  static const char* hex = "0123456789abcdef";
  for (std::uint8_t b : key) text << hex[b >> 4] << hex[b & 15];
  text << "\n";
  AtomicFile out(path);
  out.stream() << text.str();
  out.commit();
  if (::chmod(path.c_str(), S_IRUSR | S_IWUSR) != 0) throw InputError(path + ": cannot be made readable by its owner only");
}

std::vector<std::uint8_t> key_page(const std::vector<std::uint8_t>& key, int joint) {
  if (key.empty() || key.size() > kKeyPageBytes - 8) throw std::invalid_argument("a key of " + std::to_string(key.size()) + " bytes has no key page");
  if (joint < 0 || joint > protocol::kMaxJoints) {
    throw std::invalid_argument("joint " + std::to_string(joint) + ": 1 to " + std::to_string(protocol::kMaxJoints));
  }
  std::vector<std::uint8_t> page(kKeyPageBytes, 0xFF);
  const auto put = [&page](std::size_t at, std::uint32_t v) {
    for (std::size_t b = 0; b < 4; ++b) page[at + b] = static_cast<std::uint8_t>(v >> (8 * b));
  };
  put(0, static_cast<std::uint32_t>(key.size()));
  std::copy(key.begin(), key.end(), page.begin() + 4);
  if (joint > 0) put(kKeyPageBytes - 4, static_cast<std::uint32_t>(joint));
  return page;
}

boot::HardwareType parse_hardware(const std::string& name) {
  if (name == "mps2-an386") return boot::HardwareType::kMps2An386;
  if (name == "stm32g474") return boot::HardwareType::kStm32G474;
  if (name == "virtual") return boot::HardwareType::kVirtual;
  throw std::invalid_argument("unknown hardware '" + name + "': mps2-an386, stm32g474 or virtual");
}

const char* hardware_name(boot::HardwareType h) {
  switch (h) {
    case boot::HardwareType::kMps2An386: return "mps2-an386";
    case boot::HardwareType::kStm32G474: return "stm32g474";
    case boot::HardwareType::kVirtual: return "virtual";
    case boot::HardwareType::kNone: break;
  }
  return "unknown";
}

std::uint32_t parse_version(const std::string& text) {
  unsigned major = 0, minor = 0, patch = 0;
  char end = 0;
  if (std::sscanf(text.c_str(), "%u.%u.%u%c", &major, &minor, &patch, &end) != 3 || major > 255 || minor > 255 || patch > 65535) {
    throw std::invalid_argument("version '" + text + "': MAJOR.MINOR.PATCH, major and minor 0-255, patch 0-65535");
  }
  return boot::image_version(major, minor, patch);
}

std::string version_text(std::uint32_t v) {
  return std::to_string(v >> 24) + "." + std::to_string((v >> 16) & 0xFFu) + "." + std::to_string(v & 0xFFFFu);
}

std::uint32_t link_address(const std::string& body_path, const std::vector<std::uint8_t>& body, boot::HardwareType hardware) {
  const boot::SlotBodies slots = boot::slot_bodies(hardware);
  if (slots.max_bytes == 0) return 0;  // a simulated board: no addresses
  // The body's vector table: word 1 the reset handler (its Thumb bit set), inside the slot it is linked for.
  const std::uint32_t reset = body.size() >= 8 ? protocol::load_le32(body.data() + 4) & ~1u : 0;
  const int slot = boot::slot_holding(hardware, reset);
  if (slot < 0) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%08x", static_cast<unsigned>(reset));
    throw InputError(body_path + ": its reset handler (" + hex + ") is in neither slot of a " + hardware_name(hardware) +
                     " board: sign the application linked for a slot (joint-board-*-slot0.bin or -slot1.bin)");
  }
  if (body.size() > slots.max_bytes) {
    throw InputError(body_path + ": " + std::to_string(body.size()) + " bytes, more than a slot's body holds (" +
                     std::to_string(slots.max_bytes) + ")");
  }
  return slots.address[slot];
}

void write_signed_image(const std::string& body_path, const std::vector<std::uint8_t>& key, const boot::ImageInfo& info,
                        const std::string& out_path) {
  const std::vector<std::uint8_t> body = read_bytes(body_path);
  if (body.empty()) throw InputError(body_path + ": is empty: no firmware to sign");
  if (body.size() >= 4 && protocol::load_le32(body.data()) == boot::kImageMagic) {
    throw InputError(body_path + ": is already an image (it has an image header): sign the built .bin");
  }
  boot::ImageInfo i = info;
  i.body_bytes = static_cast<std::uint32_t>(body.size());
  i.link_address = link_address(body_path, body, info.hardware);
  std::uint8_t header[boot::kImageHeaderBytes];
  boot::write_image_header(i, body.data(), key.data(), key.size(), header);
  AtomicFile out(out_path);
  out.stream().write(reinterpret_cast<const char*>(header), sizeof header);
  out.stream().write(reinterpret_cast<const char*>(body.data()), static_cast<std::streamsize>(body.size()));
  out.commit();
}

std::vector<std::uint8_t> read_image_file(const std::string& path) { return read_bytes(path); }

ImageFileCheck check_image_file(const std::string& path, boot::HardwareType board, const std::vector<std::uint8_t>& key) {
  const std::vector<std::uint8_t> image = read_bytes(path);
  ImageFileCheck c;
  c.file_bytes = image.size();
  c.verdict = boot::check_image(image.data(), image.size(), board, key.data(), key.size(), c.info);
  return c;
}

}  // namespace flex::io
