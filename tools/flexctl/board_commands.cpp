// flexctl boards: every joint board on a CAN interface with its identity (a table, or --json).
// flexctl params: a board's parameters (torque loop and supervision limits) read, written (checked here, then by the
// board, confirmed by its configuration CRC) and saved into its flash, for commissioning.
// flexctl flash: the boards' firmware updated over CAN (flex/boards/board_update.hpp), or simulated boards timed.
// The protocol side is flex/boards/board_client.hpp; this file holds options and formatting.
#include <unistd.h>

#include <cstdio>
#include <map>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "flex/boards/board_client.hpp"
#include "flex/boards/board_flasher.hpp"
#include "flex/boards/board_update.hpp"
#include "flex/boards/sim_update_bus.hpp"
#include "flex/boards/param_text.hpp"
#include "flex/boot/image_header.hpp"
#include "flex/common/joint_params_record.hpp"
#include "flex/hal/socketcan/socketcan_port.hpp"
#include "flex/io/image_file.hpp"
#include "flex/io/numbers.hpp"
#include "flex/protocol/value_names.hpp"
#include "flex/robot/robot.hpp"

namespace flex::cli {

namespace {

struct BusOptions {
  std::string iface;
  bool json = false;
  double timeout_s = 0.2;
};

void add_bus(CLI::App* c, BusOptions& o) {
  c->add_option("--iface", o.iface, "CAN interface (SocketCAN), e.g. can0 or vcan0")->required();
  c->add_flag("--json", o.json, "one JSON object on stdout instead of the table");
  c->add_option("--timeout", o.timeout_s, "seconds to wait for each answer (default 0.2)")->check(CLI::Range(0.001, 60.0));
}

// CAN FD where the interface has it (the boards' states are FD frames on an FD bus); classic otherwise.
std::unique_ptr<hal::socketcan::SocketCanPort> open_port(const std::string& iface, bool& fd) {
  try {
    fd = true;
    return std::make_unique<hal::socketcan::SocketCanPort>(iface, hal::socketcan::PortOptions{true, 0});
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find("not CAN FD capable") == std::string::npos) throw;
  }
  fd = false;
  return std::make_unique<hal::socketcan::SocketCanPort>(iface, hal::socketcan::PortOptions{false, 0});
}

std::string hex32(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", v);
  return text;
}

std::string unique_id_text(const std::array<std::uint32_t, 3>& id) {
  char text[32];
  std::snprintf(text, sizeof text, "%08x%08x%08x", id[2], id[1], id[0]);  // most significant first, as a number
  return text;
}

std::string hardware_text(std::uint32_t h) {
  const char* name = io::hardware_name(static_cast<boot::HardwareType>(h));
  return std::string(name) == "unknown" ? "unknown (" + std::to_string(h) + ")" : name;
}

int run_boards(const BusOptions& o) {
  bool fd = true;
  auto port = open_port(o.iface, fd);
  boards::PortLink<hal::socketcan::SocketCanPort> link(*port);
  boards::BoardClientOptions co;
  co.fd = fd;
  co.answer_timeout_s = o.timeout_s;
  boards::BoardClient client(link, co);
  const boards::BoardList l = client.list();
  if (o.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& b : l.boards) {
      list.push_back({{"joint", b.joint},
                      {"hardware", hardware_text(b.hardware)},
                      {"hardware_type", b.hardware},
                      {"unique_id", unique_id_text(b.unique_id)},
                      {"firmware_version", io::version_text(b.firmware_version)},
                      {"build_id", hex32(b.build_id)},
                      {"bootloader_version", io::version_text(b.bootloader_version)},
                      {"config_crc", hex32(b.config_crc)}});
    }
    nlohmann::json boot = nlohmann::json::array();
    for (const auto& b : l.in_bootloader) {
      boot.push_back({{"joint", b.joint},
                      {"phase", name_or_number(protocol::boot_phase_name(b.status.phase), static_cast<int>(b.status.phase))},
                      {"received", b.status.received},
                      {"message", boards::boot_detail_text(b.status.phase, b.status.detail)}});
    }
    std::cout << nlohmann::json{{"iface", o.iface}, {"format", fd ? "fd" : "classic"}, {"boards", list}, {"enabled", l.enabled},
                                {"in_bootloader", boot}}
                     .dump()
              << "\n";
  } else {
    std::printf("%-5s  %-10s  %-24s  %-8s  %-10s  %-10s  %-10s\n", "joint", "hardware", "unique id", "firmware", "build",
                "bootloader", "config CRC");
    for (const auto& b : l.boards) {
      std::printf("%-5d  %-10s  %-24s  %-8s  %-10s  %-10s  %-10s\n", b.joint, hardware_text(b.hardware).c_str(),
                  unique_id_text(b.unique_id).c_str(), io::version_text(b.firmware_version).c_str(), hex32(b.build_id).c_str(),
                  io::version_text(b.bootloader_version).c_str(), hex32(b.config_crc).c_str());
    }
    for (const int j : l.enabled) std::printf("joint %d is enabled: boards answer only while disabled\n", j);
    for (const auto& b : l.in_bootloader) {
      std::printf("joint %d is in its bootloader: %s (flexctl flash can update it)\n", b.joint,
                  boards::boot_detail_text(b.status.phase, b.status.detail).c_str());
    }
  }
  if (l.boards.empty() && l.in_bootloader.empty()) {
    std::cerr << "flexctl boards: no board answered on " << o.iface
              << (l.enabled.empty() ? "" : " (the enabled ones answer only once disabled)") << "\n";
    return 1;
  }
  return 0;
}

struct ParamsOptions {
  BusOptions bus;
  int joint = 0;
  std::vector<std::string> get;  // empty: every parameter (with --get given)
  std::vector<std::string> set;
  bool save = false;
};

int run_params(CLI::App* cmd, const ParamsOptions& o) {
  const bool getting = cmd->count("--get") > 0;
  if (!getting && o.set.empty() && !o.save) throw CLI::RequiredError("--get, --set or --save");
  bool fd = true;
  auto port = open_port(o.bus.iface, fd);
  boards::PortLink<hal::socketcan::SocketCanPort> link(*port);
  boards::BoardClientOptions co;
  co.fd = fd;
  co.answer_timeout_s = o.bus.timeout_s;
  boards::BoardClient client(link, co);
  nlohmann::json out = {{"iface", o.bus.iface}, {"joint", o.joint}};
  const TorqueLoopParams before = client.read_params(o.joint);
  if (getting) {
    nlohmann::json values = nlohmann::json::object();
    std::vector<std::string> keys;
    for (const std::string& k : o.get) {
      if (!k.empty()) keys.push_back(k);  // a bare --get: no key
    }
    if (keys.empty()) keys = boards::param_keys();
    for (const std::string& key : keys) {
      const TorqueLoopFieldInfo& f = boards::field_named(key);  // throws naming the known keys
      const double v = boards::binary32_decimal(before.*(f.member));
      values[f.key] = v;
      if (!o.bus.json) std::cout << f.key << " = " << io::format_double(v) << "\n";
    }
    out["params"] = values;
  }
  if (!o.set.empty()) {
    const boards::ParamChange change = boards::parse_changes(o.set, before);  // checked whole here: the rule and the key
    // The whole set, so that the board holds exactly what was written (binary32 on the wire) and
    // its CRC can be predicted; the fields not given are rewritten with the values just read.
    client.write_params(o.joint, boards::all_fields(change.after));
    const std::uint32_t expected = params_record_crc(as_binary32(change.after));
    const std::uint32_t crc = client.read_page(o.joint, static_cast<std::uint8_t>(protocol::InfoPage::kConfigCrc));
    if (crc != expected) {
      throw std::runtime_error("joint " + std::to_string(o.joint) + " acknowledged the set but reports configuration CRC " + hex32(crc) +
                               ", not the " + hex32(expected) + " of what was written");
    }
    nlohmann::json set = nlohmann::json::object();
    for (const auto& [field, value] : change.values) {
      const TorqueLoopFieldInfo* f = field_info(field);
      const double was = boards::binary32_decimal(before.*(f->member)), now = boards::binary32_decimal(value);
      set[f->key] = {{"was", was}, {"now", now}};
      if (!o.bus.json) {
        std::cout << "joint " << o.joint << ": " << f->key << " = " << io::format_double(now) << " (was " << io::format_double(was) << ")\n";
      }
    }
    out["set"] = set;
    out["config_crc"] = hex32(crc);
    if (!o.bus.json) std::cout << "joint " << o.joint << ": applied, configuration CRC " << hex32(crc) << "\n";
  }
  if (o.save) {
    client.save(o.joint);
    out["saved"] = true;
    if (!o.bus.json) std::cout << "joint " << o.joint << ": saved into the board's flash\n";
  }
  if (o.bus.json) std::cout << out.dump() << "\n";
  return 0;
}

struct FlashCommandOptions {
  int simulate = 0;
  std::vector<std::string> images;  // --image, once or once per slot
  std::string key, hardware;
  BusOptions bus;
  std::vector<int> joints;
  bool all = false;
  std::string config;
  int retries = 2;
  bool classic = false;
};

// A progress bar per board on stderr: redrawn in place on a terminal, a line per quarter otherwise.
class ProgressBars {
 public:
  explicit ProgressBars(const std::vector<int>& joints) : tty_(::isatty(STDERR_FILENO) != 0) {
    for (const int j : joints) shown_[j] = -1;
  }
  void update(int joint, std::uint32_t received, std::uint32_t size) {
    if (shown_.count(joint) == 0 || size == 0) return;
    const int percent = static_cast<int>(100.0 * received / size);
    if (tty_) {
      percent_[joint] = percent;
      if (drawn_) std::fprintf(stderr, "\x1b[%zuA", shown_.size());
      for (const auto& [j, p] : shown_) {
        const int q = percent_.count(j) != 0 ? percent_[j] : 0;
        std::fprintf(stderr, "\rjoint %d [%-40s] %3d %%\x1b[K\n", j, std::string(static_cast<std::size_t>(q * 40 / 100), '#').c_str(), q);
      }
      drawn_ = true;
    } else if (percent / 25 > shown_[joint] / 25 || (percent == 100 && shown_[joint] < 100)) {
      std::fprintf(stderr, "joint %d: %3d %% (%u of %u bytes)\n", joint, percent, received, size);
    }
    shown_[joint] = std::max(shown_[joint], percent);
  }

 private:
  bool tty_, drawn_ = false;
  std::map<int, int> shown_, percent_;
};

nlohmann::json identity_json(const std::optional<boards::BoardIdentityReport>& b) {
  if (!b) return nullptr;
  return {{"firmware_version", io::version_text(b->firmware_version)}, {"build_id", hex32(b->build_id)}, {"config_crc", hex32(b->config_crc)}};
}

// The update of the boards on a CAN interface (flex/boards/board_update.hpp).
int run_flash(const FlashCommandOptions& o) {
  std::vector<std::vector<std::uint8_t>> images;
  for (const std::string& file : o.images) images.push_back(io::read_image_file(file));
  const std::vector<std::uint8_t>& image = images.front();
  std::vector<int> joints = o.joints;
  std::map<int, std::uint32_t> robot_crc;  // the robot's configuration of each joint, with --config
  if (!o.config.empty()) {
    const robot::Robot robot = robot::load_robot(o.config, {});
    if (o.all) {
      for (int j = 1; j <= robot.model.n; ++j) joints.push_back(j);
    }
    for (int j = 1; j <= robot.model.n; ++j) {
      robot_crc[j] = params_record_crc(as_binary32(robot.config.joints.at(static_cast<std::size_t>(j - 1)).torque_loop));
    }
  }
  bool fd = true;
  auto port = open_port(o.bus.iface, fd);
  boards::PortLink<hal::socketcan::SocketCanPort> link(*port);
  boards::UpdateOptions uo;
  uo.client.fd = fd;
  uo.client.answer_timeout_s = o.bus.timeout_s;
  uo.flash.answer_timeout_s = o.bus.timeout_s;
  uo.flash.classic = !fd;  // classic boot data on a classic bus (5 image bytes a frame instead of 56)
  uo.retries = o.retries;
  ProgressBars bars(joints.empty() ? std::vector<int>{1, 2, 3, 4, 5, 6, 7} : joints);
  uo.flash.progress = [&bars](int joint, std::uint32_t received, std::uint32_t size) { bars.update(joint, received, size); };
  const boards::UpdateReport r = boards::update_boards(link, joints, images, uo);
  nlohmann::json list = nlohmann::json::array();
  for (const auto& b : r.boards) {
    nlohmann::json e = {{"joint", b.joint},
                        {"ok", b.ok},
                        {"attempts", b.attempts},
                        {"message", b.message},
                        {"before", identity_json(b.before)},
                        {"after", identity_json(b.after)}};
    e["config_kept"] = b.before && b.after ? nlohmann::json(b.before->config_crc == b.after->config_crc) : nlohmann::json(nullptr);
    if (robot_crc.count(b.joint) != 0) {
      e["config_matches_robot"] = b.after ? nlohmann::json(b.after->config_crc == robot_crc[b.joint]) : nlohmann::json(nullptr);
    }
    list.push_back(e);
  }
  if (o.bus.json) {
    nlohmann::json files = nlohmann::json::array();
    for (std::size_t k = 0; k < images.size(); ++k) {
      boot::ImageInfo info;
      (void)boards::precheck_image(images[k], info);
      files.push_back({{"file", o.images[k]}, {"bytes", images[k].size()}, {"link_address", hex32(info.link_address)}});
    }
    std::cout << nlohmann::json{{"iface", o.bus.iface},
                                {"image", {{"file", o.images.front()}, {"bytes", image.size()}, {"version", io::version_text(r.image.version)},
                                           {"build_id", hex32(r.image.build_id)}, {"hardware", io::hardware_name(r.image.hardware)}}},
                                {"images", files},
                                {"elapsed_s", r.elapsed_s},
                                {"data_frames", r.data_frames},
                                {"resent_frames", r.resent_frames},
                                {"all_ok", r.all_ok()},
                                {"boards", list}}
                     .dump()
              << "\n";
  } else {
    std::printf("%-5s  %-8s  %-8s  %-10s  %-10s  %s\n", "joint", "before", "after", "config", "", "result");
    for (const auto& b : r.boards) {
      const std::string before = b.before ? io::version_text(b.before->firmware_version) : "(boot)";
      const std::string after = b.after ? io::version_text(b.after->firmware_version) : "-";
      const std::string config = b.after ? hex32(b.after->config_crc) : "-";
      const char* kept = b.before && b.after ? (b.before->config_crc == b.after->config_crc ? "kept" : "CHANGED") : "";
      std::printf("%-5d  %-8s  %-8s  %-10s  %-10s  %s\n", b.joint, before.c_str(), after.c_str(), config.c_str(), kept,
                  b.ok ? "ok" : b.message.c_str());
    }
    std::printf("%zu board(s), %s, in %.2f s\n", r.boards.size(), r.all_ok() ? "all updated" : "NOT all updated", r.elapsed_s);
  }
  return r.all_ok() ? 0 : 1;
}

// The update of `simulate` boards in their bootloaders on the simulated bus (CAN FD, 1 / 5 Mbit/s,
// the G4's flash times), twice: the first fills each board's second slot, the second is timed
// as an update of boards that run an image (the figure of the flashing time table).
int run_flash_simulated(const FlashCommandOptions& o) {
  const std::vector<std::uint8_t> image = io::read_image_file(o.images.front());
  const std::vector<std::uint8_t> key = io::read_key_file(o.key);
  boot::ImageInfo info;
  const boot::ImageCheck header = boot::check_image(image.data(), image.size(), boot::HardwareType::kNone, nullptr, 0, info);
  if (header == boot::ImageCheck::kBadMagic || header == boot::ImageCheck::kTruncated || header == boot::ImageCheck::kBadFormat) {
    throw std::runtime_error(o.images.front() + ": " + boot::describe(header));
  }
  boards::SimUpdateOptions so;
  so.boards = o.simulate;
  so.bus.fd = !o.classic;
  boards::FlashOptions fo;
  fo.classic = o.classic;
  so.layout = boards::sim_slot_layout(static_cast<std::uint32_t>((image.size() + 1023) / 1024), so.flash_pages);
  so.key = key;
  so.hardware = o.hardware.empty() ? info.hardware : io::parse_hardware(o.hardware);
  boards::SimUpdateBus bus(so);
  std::vector<int> joints;
  for (int j = 1; j <= o.simulate; ++j) joints.push_back(j);
  boards::flash_image(bus, joints, image, fo);
  for (const int j : joints) {
    bus.reboot(j);
    bus.board(j).confirm();
  }
  const double bus_before = bus.bus().stats().busy_s;
  std::vector<double> flash_before;
  for (const int j : joints) flash_before.push_back(bus.flash(j).busy_s());
  const boards::FlashReport r = boards::flash_image(bus, joints, image, fo);
  double flash_s = 0.0;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& b : r.boards) {
    const double f = bus.flash(b.joint).busy_s() - flash_before[static_cast<std::size_t>(b.joint - 1)];
    flash_s = std::max(flash_s, f);
    list.push_back({{"joint", b.joint}, {"ok", b.ok}, {"message", b.message}, {"flash_busy_s", f}});
  }
  nlohmann::json j = {{"simulated_boards", o.simulate},
                      {"image_bytes", image.size()},
                      {"bus", {{"format", o.classic ? "classic" : "fd"}, {"nominal_bitrate_bps", so.bus.nominal_bitrate_bps},
                               {"data_bitrate_bps", o.classic ? so.bus.nominal_bitrate_bps : so.bus.data_bitrate_bps}}},
                      {"end_to_end_s", r.elapsed_s},
                      {"bus_busy_s", bus.bus().stats().busy_s - bus_before},
                      {"flash_busy_s", flash_s},
                      {"data_frames", r.data_frames},
                      {"resent_frames", r.resent_frames},
                      {"passes", r.passes},
                      {"all_ok", r.all_ok()},
                      {"boards", list}};
  std::cout << j.dump() << "\n";
  return r.all_ok() ? 0 : 1;
}

}  // namespace

void add_board_commands(CLI::App& app, Action& action) {
  auto b = std::make_shared<BusOptions>();
  auto* boards_cmd = app.add_subcommand("boards", "List every joint board on a CAN interface with its identity");
  add_bus(boards_cmd, *b);
  boards_cmd->callback([b, &action] { action = [b] { return run_boards(*b); }; });

  auto p = std::make_shared<ParamsOptions>();
  auto* params_cmd = app.add_subcommand(
      "params", "Read, write and save a joint board's parameters: the torque loop and the supervision limits (commissioning; refused while the joint is enabled)");
  add_bus(params_cmd, p->bus);
  params_cmd->add_option("--joint", p->joint, "the board's joint number (1 ... 7)")->required()->check(CLI::Range(1, 7));
  auto* get = params_cmd->add_option("--get", p->get, "print a parameter (KEY as in JOINT.yaml), or every one without KEY")
                  ->expected(0, 1)
                  ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  auto* set = params_cmd->add_option("--set", p->set, "KEY=VALUE, repeatable: written as one set, applied whole or not at all")
                  ->expected(1)
                  ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  get->excludes(set);
  params_cmd->add_flag("--save", p->save, "then save the board's active set into its flash (kept across resets)");
  params_cmd->callback([p, params_cmd, &action] { action = [p, params_cmd] { return run_params(params_cmd, *p); }; });

  auto f = std::make_shared<FlashCommandOptions>();
  auto* flash_cmd = app.add_subcommand(
      "flash", "Update the joint boards' firmware over CAN (refused unless every board is disabled with its brake on)");
  flash_cmd->add_option("--iface", f->bus.iface, "CAN interface (SocketCAN), e.g. can0 or vcan0");
  flash_cmd->add_flag("--json", f->bus.json, "one JSON object on stdout instead of the table");
  flash_cmd->add_option("--timeout", f->bus.timeout_s, "seconds to wait for each answer (default 0.2)")->check(CLI::Range(0.001, 60.0));
  auto* joint = flash_cmd->add_option("--joint", f->joints, "the board's joint number (1 ... 7), repeatable")
                    ->check(CLI::Range(1, 7))
                    ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  auto* all = flash_cmd->add_flag("--all", f->all, "every board on the bus (with --config: every joint of the robot)");
  joint->excludes(all);
  flash_cmd->add_option("--config", f->config, "ROBOT.yaml: its joints for --all, and each board's configuration checked after");
  flash_cmd->add_option("--retries", f->retries, "flash again the boards whose transfer failed, this many times (default 2)")
      ->check(CLI::Range(0, 10));
  auto* simulate = flash_cmd->add_option(
      "--simulate", f->simulate,
      "instead: update N simulated boards on the simulated bus (CAN FD 1 / 5 Mbit/s, or --classic; the G4's flash times); JSON on stdout");
  simulate->check(CLI::Range(1, 7));
  flash_cmd->add_flag("--classic", f->classic, "--simulate: on classic CAN at 1 Mbit/s (classic boot data frames)")->needs(simulate);
  simulate->excludes(joint)->excludes(all);
  flash_cmd->add_option("--image", f->images,
                        "a signed image (flexctl image sign); twice: the firmware linked for each slot (a board takes the one for the slot it updates)")
      ->required()
      ->expected(1, 2);
  flash_cmd->add_option("--key", f->key, "--simulate: the robot's key the simulated boards hold");
  flash_cmd->add_option("--hardware", f->hardware, "--simulate: the simulated boards' hardware (default: the image's)");
  flash_cmd->callback([f, &action] {
    if (f->simulate > 0) {
      if (f->key.empty()) throw CLI::RequiredError("--key (with --simulate)");
      if (f->images.size() > 1) throw CLI::ValidationError("--image", "--simulate takes one image (its boards' flash has no addresses)");
      action = [f] { return run_flash_simulated(*f); };
      return;
    }
    if (f->bus.iface.empty()) throw CLI::RequiredError("--iface (or --simulate N)");
    if (f->joints.empty() && !f->all) throw CLI::RequiredError("--joint N or --all");
    action = [f] { return run_flash(*f); };
  });
}

}  // namespace flex::cli
