// flexctl image: the robot's key and signed joint-board firmware images (flex/io/image_file.hpp).
#include <sys/stat.h>

#include <iostream>
#include <string>
#include <vector>

#include "command.hpp"
#include "flex/boot/slot_addresses.hpp"
#include "flex/io/atomic_file.hpp"
#include "flex/io/image_file.hpp"
#include "flex/io/input_error.hpp"
#include "flex/protocol/messages.hpp"

namespace flex::cli {

namespace {

void print_info(const io::ImageFileCheck& c) {
  std::cout << "hardware " << io::hardware_name(c.info.hardware) << ", version " << io::version_text(c.info.version)
            << ", build " << std::hex << c.info.build_id << std::dec << ", body " << c.info.body_bytes << " bytes";
  const int slot = boot::slot_holding(c.info.hardware, c.info.link_address);
  if (slot >= 0) std::cout << ", linked for slot " << slot << " (0x" << std::hex << c.info.link_address << std::dec << ")";
  std::cout << "\n";
}

}  // namespace

void add_image_command(CLI::App& app, Action& action) {
  auto* image = app.add_subcommand("image", "Joint-board firmware images: the robot's key, signing, checking");
  image->require_subcommand(1);

  auto* keygen = image->add_subcommand("keygen", "Make a robot key (32 random bytes as hex, readable by its owner only)");
  auto key_out = std::make_shared<std::string>();
  keygen->add_option("--out", *key_out, "KEY file to write")->required();
  keygen->callback([key_out, &action] {
    action = [key_out] {
      io::make_key_file(*key_out);
      std::cerr << "flexctl image keygen: a new robot key -> " << *key_out << " (mode 0600)\n";
      return 0;
    };
  });

  struct KeyPageOptions {
    std::string key, out;
    int joint = 0;
  };
  auto page = std::make_shared<KeyPageOptions>();
  auto* page_cmd = image->add_subcommand("key-page", "Make the key page a board's bootloader reads (for a debugger to program at commissioning)");
  page_cmd->add_option("--key", page->key, "the robot's KEY file")->required();
  page_cmd->add_option("--out", page->out, "the page to write (2048 bytes)")->required();
  page_cmd->add_option("--joint", page->joint, "the board's joint number, kept in the page (an STM32G474 board's; default: its board file's)")
      ->check(CLI::Range(1, protocol::kMaxJoints));
  page_cmd->callback([page, &action] {
    action = [page] {
      refuse_output_over_input("--out", page->out, {{"--key", page->key}});
      const std::vector<std::uint8_t> bytes = io::key_page(io::read_key_file(page->key), page->joint);
      io::AtomicFile out(page->out);
      out.stream().write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
      out.commit();
      if (::chmod(page->out.c_str(), S_IRUSR | S_IWUSR) != 0) throw io::InputError(page->out + ": cannot be made readable by its owner only");
      std::cerr << "flexctl image key-page: " << page->key << " -> " << page->out << " (" << bytes.size() << " bytes, mode 0600)\n";
      return 0;
    };
  });

  struct SignOptions {
    std::string body, key, hardware, version, out;
    std::uint32_t build_id = 0;
  };
  auto sign = std::make_shared<SignOptions>();
  auto* sign_cmd = image->add_subcommand("sign", "Make a signed image (header with HMAC-SHA256 tag, then the body) from a built .bin");
  sign_cmd->add_option("--image", sign->body, "the built application .bin")->required();
  sign_cmd->add_option("--key", sign->key, "the robot's KEY file (flexctl image keygen)")->required();
  sign_cmd->add_option("--hardware", sign->hardware, "the board: mps2-an386, stm32g474 or virtual")->required();
  sign_cmd->add_option("--version", sign->version, "the firmware's version, MAJOR.MINOR.PATCH")->required();
  sign_cmd->add_option("--build-id", sign->build_id, "the build id the board reports (default 0)");
  sign_cmd->add_option("--out", sign->out, "the signed image to write")->required();
  sign_cmd->callback([sign, &action] {
    action = [sign] {
      refuse_output_over_input("--out", sign->out, {{"--image", sign->body}, {"--key", sign->key}});
      boot::ImageInfo info;
      info.hardware = io::parse_hardware(sign->hardware);
      info.version = io::parse_version(sign->version);
      info.build_id = sign->build_id;
      const std::vector<std::uint8_t> key = io::read_key_file(sign->key);
      io::write_signed_image(sign->body, key, info, sign->out);
      const io::ImageFileCheck c = io::check_image_file(sign->out, info.hardware, key);
      if (c.verdict != boot::ImageCheck::kOk) throw std::runtime_error(std::string("the signed image does not check: ") + boot::describe(c.verdict));
      print_info(c);
      std::cerr << "flexctl image sign: " << sign->body << " -> " << sign->out << " (" << c.file_bytes << " bytes)\n";
      return 0;
    };
  });

  struct CheckOptions {
    std::string image, key, hardware;
  };
  auto check = std::make_shared<CheckOptions>();
  auto* check_cmd = image->add_subcommand("check", "Check an image as a board's bootloader does (exit 1 if it would refuse it)");
  check_cmd->add_option("--image", check->image, "the image file")->required();
  check_cmd->add_option("--key", check->key, "the robot's KEY file")->required();
  check_cmd->add_option("--hardware", check->hardware, "the board: mps2-an386, stm32g474 or virtual")->required();
  check_cmd->callback([check, &action] {
    action = [check] {
      const io::ImageFileCheck c = io::check_image_file(check->image, io::parse_hardware(check->hardware), io::read_key_file(check->key));
      if (c.verdict != boot::ImageCheck::kOk) {
        std::cerr << "flexctl image check: " << check->image << ": refused: " << boot::describe(c.verdict) << "\n";
        return 1;
      }
      print_info(c);
      std::cerr << "flexctl image check: " << check->image << ": accepted\n";
      return 0;
    };
  });
}

}  // namespace flex::cli
