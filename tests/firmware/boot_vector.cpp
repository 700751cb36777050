// Inputs for the bootloader image under QEMU (tests/firmware/bootloader_qemu.py), made with the
// protocol's own encoders:
//   boot_vector frames IMAGE OUT [JOINT]   the bus a flasher drives for one board (board_io.hpp's
//                                          can_rx records, one group per tick): begin, ticks for
//                                          the erase, a boot data frame per tick, end, start
//   boot_vector config STIFFNESS OUT       a configuration page pair holding a saved parameter set
//                                          (the defaults with that stiffness), as a board saves
//                                          it; prints the set's configuration CRC
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "flex/common/joint_params_record.hpp"
#include "flex/firmware/board_io.hpp"
#include "flex/firmware/params_storage.hpp"
#include "flex/hal/sim/sim_flash.hpp"
#include "flex/protocol/codec.hpp"
#include "flex/protocol/crc.hpp"

using namespace flex;

namespace {

struct Out {
  std::FILE* f;
  bool write(const std::uint8_t* p, int n) { return std::fwrite(p, 1, static_cast<std::size_t>(n), f) == static_cast<std::size_t>(n); }
};

int frames(const std::string& image_path, const std::string& out_path, int joint) {
  std::ifstream in(image_path, std::ios::binary);
  const std::vector<std::uint8_t> image((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (image.empty()) {
    std::fprintf(stderr, "boot_vector: %s: no image\n", image_path.c_str());
    return 1;
  }
  Out out{std::fopen(out_path.c_str(), "wb")};
  if (out.f == nullptr) return 1;
  std::uint8_t counter = 0;
  const auto tick = [&](const std::vector<protocol::CanFrame>& fs) { fw::board_io::write_frames(out, fs.data(), static_cast<int>(fs.size())); };
  const auto command = [&](protocol::BootOp op, std::uint32_t value) {
    tick({protocol::encode_boot_command({op, value, counter++}, joint)});
  };
  command(protocol::BootOp::kBegin, static_cast<std::uint32_t>(image.size()));
  for (int k = 0; k < 64; ++k) tick({});  // the erase: a page a tick, 32 pages
  for (std::size_t offset = 0; offset < image.size(); offset += protocol::kBootDataBytes) {
    protocol::BootDataMsg d;
    d.offset = static_cast<std::uint32_t>(offset);
    for (std::size_t i = 0; i < static_cast<std::size_t>(protocol::kBootDataBytes); ++i) d.data[i] = offset + i < image.size() ? image[offset + i] : 0xFF;
    tick({protocol::encode_boot_data(d)});
  }
  protocol::Crc32P4 crc;
  crc.add(image.data(), image.size());
  command(protocol::BootOp::kEnd, crc.value());
  command(protocol::BootOp::kStart, 0);
  for (int k = 0; k < 4; ++k) tick({});
  return std::fclose(out.f) == 0 ? 0 : 1;
}

int config(double stiffness, const std::string& out_path) {
  hal::sim::SimFlash flash(2);
  fw::FlashParamsStorage<hal::sim::SimFlash> storage(flash, 0);
  TorqueLoopParams p;
  p.stiffness_Nm_per_rad = stiffness;
  p = as_binary32(p);
  if (!storage.begin_save(p)) return 1;
  while (storage.step() == fw::ParamsStorage::Step::kBusy) {
  }
  std::FILE* f = std::fopen(out_path.c_str(), "wb");
  if (f == nullptr || std::fwrite(flash.bytes().data(), 1, flash.bytes().size(), f) != flash.bytes().size()) return 1;
  std::printf("0x%08x\n", params_record_crc(p));
  return std::fclose(f) == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "";
  if (what == "frames" && (argc == 4 || argc == 5)) return frames(argv[2], argv[3], argc == 5 ? std::atoi(argv[4]) : 1);
  if (what == "config" && argc == 4) return config(std::atof(argv[2]), argv[3]);
  std::fprintf(stderr, "usage: boot_vector frames IMAGE OUT [JOINT] | config STIFFNESS OUT\n");
  return 2;
}
