#include "flex/boards/board_update.hpp"

#include <algorithm>
#include <map>

#include "flex/boot/slot_addresses.hpp"
#include "flex/io/image_file.hpp"
#include "flex/protocol/value_names.hpp"

namespace flex::boards {

namespace {

std::string joint_name(int joint) { return "joint " + std::to_string(joint); }

bool wrong_slot(const BoardFlashResult& r) {
  return r.phase == protocol::BootPhase::kRefused && r.detail == static_cast<std::uint8_t>(boot::ImageCheck::kWrongSlot);
}

// A failure another transfer can mend: not an image the board refuses on its own checks.
bool transfer_failure(const BoardFlashResult& r) {
  if (r.phase == protocol::BootPhase::kRefused) return r.detail == protocol::kBootDetailTransferCrc;
  return r.phase != protocol::BootPhase::kApplication;  // an enabled board's refusal stands
}

}  // namespace

bool UpdateReport::all_ok() const {
  return !boards.empty() && std::all_of(boards.begin(), boards.end(), [](const BoardUpdate& b) { return b.ok; });
}

boot::ImageCheck precheck_image(const std::vector<std::uint8_t>& image, boot::ImageInfo& info) {
  const boot::ImageCheck header = boot::check_image(image.data(), image.size(), boot::HardwareType::kNone, nullptr, 0, info);
  if (header != boot::ImageCheck::kWrongHardware) return header;  // no header, or not one this protocol knows
  return boot::check_image(image.data(), image.size(), info.hardware, nullptr, 0, info);
}

UpdateReport update_boards(BoardLink& link, std::vector<int> joints, const std::vector<std::uint8_t>& image, const UpdateOptions& o) {
  return update_boards(link, std::move(joints), std::vector<std::vector<std::uint8_t>>{image}, o);
}

UpdateReport update_boards(BoardLink& link, std::vector<int> joints, const std::vector<std::vector<std::uint8_t>>& images,
                           const UpdateOptions& o) {
  UpdateReport report;
  if (images.empty()) throw BoardError("refused, nothing was sent: no image");
  for (std::size_t k = 0; k < images.size(); ++k) {
    boot::ImageInfo info;
    const boot::ImageCheck check = precheck_image(images[k], info);
    if (check != boot::ImageCheck::kBadTag) throw BoardError("refused, nothing was sent: " + std::string(boot::describe(check)));
    const boot::SlotBodies slots = boot::slot_bodies(info.hardware);
    if (slots.max_bytes != 0 && boot::slot_holding(info.hardware, info.link_address) < 0) {
      throw BoardError("refused, nothing was sent: the image is linked for neither slot of a " + std::string(io::hardware_name(info.hardware)) +
                       " board (a standalone image, or signed without its link address)");
    }
    if (k == 0) {
      report.image = info;
    } else if (info.hardware != report.image.hardware || info.version != report.image.version || info.build_id != report.image.build_id) {
      throw BoardError("refused, nothing was sent: the images are not one firmware for two slots (hardware, version and build id differ)");
    } else if (info.link_address == report.image.link_address) {
      throw BoardError("refused, nothing was sent: two images linked for the same slot");
    }
  }
  const double t0 = link.now_s();
  BoardClient client(link, o.client);
  const BoardList list = client.list();
  std::map<int, BoardIdentityReport> running;
  for (const auto& b : list.boards) running[b.joint] = b;
  std::map<int, bool> in_bootloader;
  for (const auto& b : list.in_bootloader) in_bootloader[b.joint] = true;
  if (joints.empty()) {
    for (const auto& [j, b] : running) joints.push_back(j);
    for (const auto& [j, b] : in_bootloader) joints.push_back(j);
    std::sort(joints.begin(), joints.end());
  }
  // Every board of the update must be safe to take it, or none is touched.
  for (const int j : list.enabled) {
    throw BoardError("refused, nothing was sent: " + joint_name(j) +
                     " is enabled (an update needs every board disabled, its brake on: stop the node first)");
  }
  if (joints.empty()) throw BoardError("refused, nothing was sent: no board answered on the bus");
  for (const int j : joints) {
    if (running.count(j) == 0 && in_bootloader.count(j) == 0) {
      throw BoardError("refused, nothing was sent: " + joint_name(j) + " did not answer (no board with that joint number, or it is off)");
    }
    const std::optional<protocol::JointState> state = client.seen_state(j);
    if (state && *state != protocol::JointState::kReady && *state != protocol::JointState::kBoot) {
      const char* name = protocol::state_name(*state);
      throw BoardError("refused, nothing was sent: " + joint_name(j) + " is in " + (name != nullptr ? name : "an unknown state") +
                       " (an update needs it disabled, motor off and brake on: ready or boot)");
    }
    if (running.count(j) != 0 && running[j].hardware != static_cast<std::uint32_t>(report.image.hardware)) {
      throw BoardError("refused, nothing was sent: " + joint_name(j) + " is a " +
                       io::hardware_name(static_cast<boot::HardwareType>(running[j].hardware)) + " board, the image is for " +
                       io::hardware_name(report.image.hardware));
    }
  }
  std::map<int, BoardFlashResult> results;
  std::map<int, int> attempts;
  std::map<int, std::size_t> image_of;  // the image each board is given (the next after a kWrongSlot)
  std::vector<int> todo = joints;
  for (int attempt = 0; attempt <= o.retries && !todo.empty();) {
    std::map<std::size_t, std::vector<int>> groups;  // the boards of each image, flashed together
    for (const int j : todo) groups[image_of[j]].push_back(j);
    std::vector<int> again;
    bool other_slot = false;
    for (const auto& [k, group] : groups) {
      const FlashReport r = flash_image(link, group, images[k], o.flash);
      report.data_frames += r.data_frames;
      report.resent_frames += r.resent_frames;
      for (const BoardFlashResult& b : r.boards) {
        results[b.joint] = b;
        ++attempts[b.joint];
        if (!b.ok && wrong_slot(b) && image_of[b.joint] + 1 < images.size()) {
          ++image_of[b.joint];  // the image for its other slot: not a retry
          other_slot = true;
          again.push_back(b.joint);
        } else if (!b.ok && transfer_failure(b)) {
          again.push_back(b.joint);
        } else if (!b.ok && wrong_slot(b)) {
          results[b.joint].message += images.size() == 1 ? " (give the image for the other slot too: --image twice)" : "";
        }
      }
    }
    todo = again;
    if (!other_slot) ++attempt;
  }
  // The started boards reset into the new image: each asked for its identity until it answers.
  std::map<int, BoardIdentityReport> after;
  const double until = link.now_s() + o.boot_timeout_s;
  for (;;) {
    for (const int j : joints) {
      if (!results[j].ok || after.count(j) != 0) continue;
      try {
        after[j] = client.identity(j);
      } catch (const BoardError&) {  // not up yet
      }
    }
    const bool waiting = std::any_of(joints.begin(), joints.end(), [&](int j) { return results[j].ok && after.count(j) == 0; });
    if (!waiting || link.now_s() >= until) break;
  }
  for (const int j : joints) {
    BoardUpdate u;
    u.joint = j;
    u.attempts = attempts[j];
    if (running.count(j) != 0) u.before = running[j];
    if (after.count(j) != 0) u.after = after[j];
    const BoardFlashResult& r = results[j];
    if (!r.ok) {
      u.message = r.message;
    } else if (!u.after) {
      u.message = joint_name(j) + ": verified and started, but its new image did not answer within " +
                  std::to_string(o.boot_timeout_s) + " s";
    } else if (u.after->firmware_version != report.image.version || u.after->build_id != report.image.build_id) {
      u.message = joint_name(j) + ": started, but it runs " + io::version_text(u.after->firmware_version) + ", not the image's " +
                  io::version_text(report.image.version) + " (its bootloader kept the previous image)";
    } else {
      u.ok = true;
      u.message = joint_name(j) + ": runs " + io::version_text(u.after->firmware_version);
    }
    report.boards.push_back(u);
  }
  report.elapsed_s = link.now_s() - t0;
  return report;
}

}  // namespace flex::boards
