#include "flex/hal/mps2_an386/application_boot.hpp"

#include "flex/common/version.hpp"
#include "flex/firmware/board_io.hpp"
#include "flex/hal/file_can_port.hpp"
#include "flex/firmware/params_storage.hpp"
#include "flex/firmware/updater.hpp"
#include "flex/hal/armv7m.hpp"
#include "flex/hal/mps2_an386/board.hpp"
#include "flex/hal/mps2_an386/console.hpp"
#include "flex/hal/mps2_an386/fault_record.hpp"
#include "flex/hal/mps2_an386/flash_map.hpp"
#include "flex/hal/mps2_an386/semihosting.hpp"

namespace flex::hal::mps2 {

namespace {

std::uint32_t vector_table() { return *reinterpret_cast<const volatile std::uint32_t*>(armv7m::scb::kVtor); }

bool started_by_bootloader() { return vector_table() == kBodyAddress[0] || vector_table() == kBodyAddress[1]; }

struct NoSink {  // the board's answers are not recorded here
  bool write(const std::uint8_t*, int) { return true; }
};

Text g_text;

}  // namespace

std::uint32_t running_version() {
  if (!started_by_bootloader()) return kProjectVersion;
  const auto* header = reinterpret_cast<const volatile std::uint32_t*>(vector_table() - update_layout().body_offset);
  return header[0] == boot::kImageMagic ? header[3] : kProjectVersion;  // image_header.hpp: the version at byte 12
}

int run_started_by_bootloader(const char* frames_in, int joint, fw::JointApp& app) {
  Text& t = g_text;
  SsramFlash config = config_flash(), update = update_flash();
  SemihostingFile rx;
  fw::FlashParamsStorage<SsramFlash> storage(config, 0);
  fw::JointAppConfig c;
  c.joint = joint;
  c.identity = board_identity(joint);
  c.identity.firmware_version = running_version();
  c.storage = &storage;
  TorqueLoopParams saved;
  const auto loaded = storage.load(saved);
  const bool kept = loaded.found && loaded.check.ok();
  if (kept) c.params = saved;
  if (!fw::JointApp::create(c, app)) return 1;  // the image's defaults or a set it saved: both pass the rules
  t << "{\"mode\":\"application\"";
  t.field("firmware_version", c.identity.firmware_version).field("vectors", vector_table());
  t.field("config_found", kept ? 1 : 0).field("config_crc", app.config_crc()) << "}\n";
  t.flush();
  const Handover h = handover();
  if (!started_by_bootloader() || h.magic != kHandoverMagic) return 0;  // nothing handed over: done
  if (!rx.open(frames_in, OpenMode::kReadBinary) || !rx.seek(h.frames_offset)) return 1;
  NoSink none;
  hal::FileCanPort<SemihostingFile, NoSink> port(rx, none);
  bool confirmed = false;
  for (std::uint32_t tick = 0;; ++tick) {
    protocol::CanFrame frames[fw::board_io::kMaxFramesPerTick];
    int n = 0;
    if (port.receive([&](const protocol::CanFrame& f) { frames[n++] = f; }) < 0) break;
    fw::JointOutputs out;
    app.tick(frames, n, fw::JointInputs{}, out);
    if (app.bootloader_requested()) {
      handover() = {kHandoverMagic, kStayInBootloader, rx.position()};
      semihost_write0("{\"mode\":\"application\",\"what\":\"begin: to the bootloader\"}\n");
      rx.close();
      system_reset();
    }
    if (!confirmed && tick >= kConfirmTicks && app.state() != protocol::JointState::kFault) {
      fw::Updater<SsramFlash> updater(update, update_layout(), boot::HardwareType::kMps2An386, nullptr, 0, joint);
      confirmed = updater.confirm();
      semihost_write0(confirmed ? "{\"mode\":\"application\",\"what\":\"confirmed\"}\n"
                                : "{\"mode\":\"application\",\"what\":\"not confirmed\"}\n");
    }
  }
  rx.close();
  semihost_write0("{\"mode\":\"application\",\"what\":\"bus ended\"}\n");
  return 0;
}

}  // namespace flex::hal::mps2
