// The bootloader image for the MPS2 AN386 (joint-boot-mps2.elf, at 0x00000000; flash_map.hpp).
// At power-up it decides what to start (fw::Updater::decide_boot: the trial's count and its
// return), then listens for a firmware update over the board's CAN port for a window of
// kWindowTicks: a begin addressed to its joint keeps it in control until the update ends; an
// image verified and started is started as after a reset (the decision taken again). With no
// valid image it stays in control, and so it does when the application reset into it to take an
// update (flash_map.hpp's handover). It never writes below the end of its own 64 KiB, and the
// configuration's pages are outside the update's slots: an update keeps them.
//
// In QEMU the CAN port is a pair of semihosting files (board_io.hpp's can_rx and can_tx records,
// one group per tick of 1/3 ms), from the command line (QEMU -append):
//   boot FRAMES_IN STATUS_OUT [JOINT]
// On the console: a JSON line for what it did; then the application's own output once it starts.
// The robot's key: provisioned at flash_map.hpp's kKeyAddress (u32 length, then the key) by a
// debugger or QEMU's loader device; none (erased): every image is refused.
// Exit code: 1 when it ends in control without a started image (an update refused or failed,
// or none), 2 usage.
#include <cstdint>

#include "flex/firmware/board_io.hpp"
#include "flex/hal/file_can_port.hpp"
#include "flex/firmware/boot_session.hpp"
#include "flex/firmware/updater.hpp"
#include "flex/hal/armv7m.hpp"
#include "flex/hal/mps2_an386/console.hpp"
#include "flex/hal/mps2_an386/flash_map.hpp"
#include "flex/hal/mps2_an386/semihosting.hpp"

using namespace flex;
using namespace flex::hal::mps2;

namespace {

// The window after power-up in which a begin keeps the bootloader in control: 100 ms of ticks.
constexpr std::uint32_t kWindowTicks = 300;
constexpr std::uint32_t kBootloaderVersion = boot::image_version(1, 0, 0);

char g_cmdline[512];
Text g_text;
SemihostingFile g_rx, g_tx;
SsramFlash g_flash = update_flash();

std::uint32_t parse(const char* s) {
  std::uint32_t v = 0;
  while (*s >= '0' && *s <= '9') v = v * 10 + static_cast<std::uint32_t>(*s++ - '0');
  return v;
}

// The provisioned key: its length (1 ... kMaxKeyBytes) and bytes; 0 when none is there.
std::uint32_t provisioned_key(const std::uint8_t*& key) {
  const auto length = *reinterpret_cast<const volatile std::uint32_t*>(kKeyAddress);
  key = reinterpret_cast<const std::uint8_t*>(kKeyAddress + 4);
  return length >= 1 && length <= kMaxKeyBytes ? length : 0;
}

// Starts the image whose body (vector table first) is at vectors: VTOR there, its stack, its reset.
// The application learns where the recorded bus stands (the handover).
[[noreturn]] void start_application(std::uint32_t vectors) {
  handover() = {kHandoverMagic, 0, g_rx.position()};
  g_rx.close();
  g_tx.close();
  const auto* v = reinterpret_cast<const volatile std::uint32_t*>(vectors);
  const std::uint32_t stack = v[0], reset = v[1];
  __asm__ volatile("cpsid i" ::: "memory");
  *reinterpret_cast<volatile std::uint32_t*>(hal::armv7m::scb::kVtor) = vectors;
  __asm__ volatile("dsb\n isb\n msr msp, %0\n cpsie i\n bx %1" ::"r"(stack), "r"(reset) : "memory");
  __builtin_unreachable();
}

// The recorded bus as the boot session's port: a tick's frames in, the answers out.
struct RecordedPort {
  hal::FileCanPort<SemihostingFile, SemihostingFile> in{g_rx, g_tx};
  template <typename Deliver>
  int receive(Deliver&& d) { return in.receive(d); }
  bool send(const protocol::CanFrame* frames, int n) { return fw::board_io::write_frames(g_tx, frames, n); }
};

const char* phase_text(protocol::BootPhase p) {
  switch (p) {
    case protocol::BootPhase::kIdle: return "idle";
    case protocol::BootPhase::kErasing: return "erasing";
    case protocol::BootPhase::kReceiving: return "receiving";
    case protocol::BootPhase::kVerified: return "verified";
    case protocol::BootPhase::kRefused: return "refused";
    case protocol::BootPhase::kFailed: return "failed";
    case protocol::BootPhase::kApplication: return "application";
  }
  return "unknown";
}

}  // namespace

int main() {
  char* words[5] = {};
  const int length = semihost_cmdline(g_cmdline, sizeof g_cmdline);
  const int count = length < 0 ? 0 : split(g_cmdline, words, 5);
  if (count < 4 || count > 5 || !equal(words[1], "boot")) {
    semihost_write0("usage: joint-boot-mps2.elf boot FRAMES_IN STATUS_OUT [JOINT]\n");
    return 2;
  }
  const int joint = count == 5 ? static_cast<int>(parse(words[4])) : 1;
  const std::uint8_t* key = nullptr;
  const std::uint32_t key_bytes = provisioned_key(key);
  static fw::Updater<SsramFlash> updater(g_flash, update_layout(), boot::HardwareType::kMps2An386, key, key_bytes, joint);
  fw::Updater<SsramFlash>::Boot b = updater.decide_boot();
  // Asked by the application to stay (it took an update's begin and reset): no window, and the
  // recorded bus goes on where the application left it.
  const Handover h = handover();
  const bool stay = h.magic == kHandoverMagic && h.request == kStayInBootloader;
  handover().request = 0;
  Text& t = g_text;
  const auto report = [&](const char* what) {
    t << "{\"mode\":\"bootloader\",\"what\":\"" << what << "\",\"phase\":\"" << phase_text(updater.phase()) << "\"";
    t.field("detail", updater.detail()).field("received", updater.received()).field("rejected", updater.rejected());
    t.field("key_bytes", key_bytes).field("bootloader_version", kBootloaderVersion).field("reverted", b.reverted ? 1 : 0);
    if (b.start) t.field("slot", b.slot).field("version", b.info.version).field("vectors", kBodyAddress[b.slot]);
    t.field("stay", stay ? 1 : 0);
    t << "}\n";
    t.flush();
  };
  if (!g_rx.open(words[2], OpenMode::kReadBinary) || !g_tx.open(words[3], OpenMode::kWriteBinary) ||
      (h.magic == kHandoverMagic && !g_rx.seek(h.frames_offset))) {
    report("the frame files cannot be opened");
    return 2;
  }
  RecordedPort port;
  const fw::BootSessionResult<SsramFlash> r = fw::run_boot_session(updater, b, port, stay, kWindowTicks);
  b = r.start;
  switch (r.end) {
    case fw::BootEnd::kStartVerified: report("started the verified image"); break;
    case fw::BootEnd::kWindowElapsed: report("no update within the window after power-up"); break;
    case fw::BootEnd::kBusEnded: report("no update: the bus ended"); break;
    case fw::BootEnd::kStayInControl: break;
  }
  if (r.end != fw::BootEnd::kStayInControl && b.start) start_application(kBodyAddress[b.slot]);
  g_rx.close();
  g_tx.close();
  if (r.end == fw::BootEnd::kStayInControl) {
    report(r.updating ? "the update did not complete: staying in control" : "no image to start: staying in control");
  }
  return 1;
}
