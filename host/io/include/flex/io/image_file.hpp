// Joint-board firmware images as files (common/boot/image_header.hpp): a robot's key file, a
// signed image made from a built body, an image file checked as a board's bootloader checks it.
// Errors are InputError with the file's name.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "flex/boot/image_header.hpp"

namespace flex::io {

// A key file: the key as hex on one line (16 to 64 bytes; comments after '#' and blank lines
// allowed). make_key_file writes 32 random bytes (/dev/urandom), readable by its owner only.
std::vector<std::uint8_t> read_key_file(const std::string& path);
void make_key_file(const std::string& path);

// The key page a board's bootloader reads its key from (hal/stm32g474/memory_map.hpp's kKeyAddress,
// hal/mps2_an386/flash_map.hpp's): the key's length as a little-endian u32, the key, the rest of
// the 2 KiB page erased (0xFF), as a debugger programs it at commissioning; joint 1 ... 7: the
// board's joint number in the page's last word (an STM32G474 board's; 0: none, the board file's).
inline constexpr std::size_t kKeyPageBytes = 2048;
std::vector<std::uint8_t> key_page(const std::vector<std::uint8_t>& key, int joint = 0);

// "mps2-an386" / "stm32g474" (the names flexctl takes) and back.
boot::HardwareType parse_hardware(const std::string& name);  // throws std::invalid_argument naming the choices
const char* hardware_name(boot::HardwareType h);
// "MAJOR.MINOR.PATCH" (each within its field) -> image_version(); throws std::invalid_argument.
std::uint32_t parse_version(const std::string& text);
std::string version_text(std::uint32_t version);

// Where a built body runs (the header's link address): the slot of info.hardware whose body holds
// its reset vector (boot/slot_addresses.hpp); 0 for a board without addresses (virtual). InputError
// for a body linked for neither slot (a standalone image) or larger than a slot.
std::uint32_t link_address(const std::string& body_path, const std::vector<std::uint8_t>& body, boot::HardwareType hardware);

// The image: the header for body_path's bytes (its link address found), signed with the key, then the body.
void write_signed_image(const std::string& body_path, const std::vector<std::uint8_t>& key, const boot::ImageInfo& info,
                        const std::string& out_path);

// An image file's bytes (InputError naming the file when it cannot be read).
std::vector<std::uint8_t> read_image_file(const std::string& path);

struct ImageFileCheck {
  boot::ImageCheck verdict = boot::ImageCheck::kBadMagic;
  boot::ImageInfo info;
  std::uint64_t file_bytes = 0;
};
ImageFileCheck check_image_file(const std::string& path, boot::HardwareType board, const std::vector<std::uint8_t>& key);

}  // namespace flex::io
