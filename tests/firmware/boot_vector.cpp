// Inputs for the bootloader image under QEMU (tests/firmware/bootloader_qemu.py), made with the
// protocol's own encoders:
//   boot_vector frames IMAGE OUT [JOINT]   the bus a flasher drives for one board (board_io.hpp's
//                                          can_rx records, one group per tick): begin, ticks for
//                                          the erase, a boot data frame per tick, end, start
//   boot_vector session FIRST SECOND OUT   two updates, the second begun while the first image
//                [JOINT]                   runs (session() below)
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

std::vector<std::uint8_t> read_image(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> image((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (image.empty()) std::fprintf(stderr, "boot_vector: %s: no image\n", path.c_str());
  return image;
}

// The recorded bus, a group of frames per tick.
class Bus {
 public:
  Bus(const std::string& path, int joint) : out_{std::fopen(path.c_str(), "wb")}, joint_(joint) {}
  bool ok() const { return out_.f != nullptr; }
  void tick(const std::vector<protocol::CanFrame>& fs = {}) { fw::board_io::write_frames(out_, fs.data(), static_cast<int>(fs.size())); }
  void idle(int ticks) {
    for (int k = 0; k < ticks; ++k) tick();
  }
  void command(protocol::BootOp op, std::uint32_t value) { tick({protocol::encode_boot_command({op, value, counter_++}, joint_)}); }
  // What a flasher sends for one image: begin, time for the erase (a page a tick, 32 pages), a
  // boot data frame per tick, end, start.
  void update(const std::vector<std::uint8_t>& image) {
    command(protocol::BootOp::kBegin, static_cast<std::uint32_t>(image.size()));
    idle(64);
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
  }
  int close() { return std::fclose(out_.f) == 0 ? 0 : 1; }

 private:
  Out out_;
  int joint_;
  std::uint8_t counter_ = 0;
};

int frames(const std::string& image_path, const std::string& out_path, int joint) {
  const std::vector<std::uint8_t> image = read_image(image_path);
  Bus bus(out_path, joint);
  if (image.empty() || !bus.ok()) return 1;
  bus.update(image);
  bus.idle(4);
  return bus.close();
}

// Two updates: the first into the board's bootloader; its image runs long enough to confirm
// itself; then the second, whose begin the application takes (it resets into its bootloader),
// the begin repeated as a flasher does for a board that reset, and its image runs and confirms.
int session(const std::string& first_path, const std::string& second_path, const std::string& out_path, int joint) {
  const std::vector<std::uint8_t> first = read_image(first_path), second = read_image(second_path);
  Bus bus(out_path, joint);
  if (first.empty() || second.empty() || !bus.ok()) return 1;
  bus.update(first);
  bus.idle(400);
  bus.command(protocol::BootOp::kBegin, static_cast<std::uint32_t>(second.size()));  // the application's
  bus.idle(4);
  bus.update(second);
  bus.idle(400);
  return bus.close();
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
  if (what == "session" && (argc == 5 || argc == 6)) return session(argv[2], argv[3], argv[4], argc == 6 ? std::atoi(argv[5]) : 1);
  if (what == "config" && argc == 4) return config(std::atof(argv[2]), argv[3]);
  std::fprintf(stderr, "usage: boot_vector frames IMAGE OUT [JOINT] | session FIRST SECOND OUT [JOINT] | config STIFFNESS OUT\n");
  return 2;
}
