// flexctl dbc: the protocol's DBC file on stdout (common/protocol/flexjoint.dbc is this output).
// flexctl bus-budget: the worst-case bus time of one node cycle for the configured bus.
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "flex/canbus/budget.hpp"
#include "flex/canbus/dbc.hpp"
#include "flex/io/robot_config.hpp"
#include "flex/robot/bus_load.hpp"
#include "flex/protocol/messages.hpp"

namespace flex::cli {

namespace {

std::string hex_id(std::uint32_t id) {
  char buf[12];
  std::snprintf(buf, sizeof buf, "0x%03X", id);
  return buf;
}

std::string percent(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", fraction * 100);
  return buf;
}

nlohmann::json budget_json(const canbus::Budget& b) {
  nlohmann::json frames = nlohmann::json::array();
  for (const auto& f : b.frames) {
    frames.push_back({{"name", f.name},
                      {"id", f.id},
                      {"id_hex", hex_id(f.id)},
                      {"payload_bytes", f.payload_bytes},
                      {"worst_case_bits", f.worst_case_bits},
                      {"nominal_bits", f.nominal_bits},
                      {"data_bits", f.data_bits},
                      {"worst_case_time_s", f.worst_case_time_s},
                      {"cyclic", f.cyclic}});
  }
  return {{"format", b.bus.fd ? "fd" : "classic"},
          {"nominal_bitrate_bps", b.bus.nominal_bitrate_bps},
          {"data_bitrate_bps", b.bus.fd ? b.bus.data_bitrate_bps : b.bus.nominal_bitrate_bps},
          {"joints", b.joints},
          {"sporadic_reserve_frames", b.bus.sporadic_reserve_frames},
          {"cycle_rate_hz", b.cycle_rate_hz},
          {"worst_case_bus_time_s", b.worst_case_bus_time_s},
          {"load", b.load},
          {"load_limit", b.bus.load_limit},
          {"within_load_limit", b.load <= b.bus.load_limit},
          {"fits", b.load <= 1.0},
          {"max_rate_hz", b.max_rate_hz},
          {"max_rate_at_load_limit_hz", b.max_rate_at_load_limit_hz},
          {"frames", frames}};
}

void print_text(const canbus::Budget& b) {
  std::cout << (b.bus.fd ? "CAN FD" : "classic CAN") << ", " << b.bus.nominal_bitrate_bps / 1e6 << " Mbit/s nominal";
  if (b.bus.fd) std::cout << ", " << b.bus.data_bitrate_bps / 1e6 << " Mbit/s data";
  std::cout << "; " << b.joints << " joints at " << b.cycle_rate_hz << " Hz\n";
  std::cout << std::left << std::setw(44) << "frame" << std::right << std::setw(7) << "id" << std::setw(7) << "bytes"
            << std::setw(7) << "bits" << std::setw(11) << "time (us)" << "\n";
  for (const auto& f : b.frames) {
    std::cout << std::left << std::setw(44) << f.name << std::right << std::setw(7) << hex_id(f.id) << std::setw(7) << f.payload_bytes
              << std::setw(7) << f.worst_case_bits << std::setw(11) << std::fixed << std::setprecision(1)
              << f.worst_case_time_s * 1e6 << "\n";
  }
  std::cout << std::setprecision(1) << "worst-case bus time per cycle " << b.worst_case_bus_time_s * 1e6 << " us, load "
            << b.load * 100 << " % (limit " << b.bus.load_limit * 100 << " %); highest rate " << std::setprecision(0)
            << b.max_rate_hz << " Hz, " << b.max_rate_at_load_limit_hz << " Hz within the limit\n";
}

}  // namespace

void add_bus_commands(CLI::App& app, Action& action) {
  auto* dbc = app.add_subcommand("dbc", "Print the CAN protocol as a DBC file (Vector CAN database)");
  dbc->callback([&action] {
    action = [] {
      std::cout << canbus::protocol_dbc(protocol::kMaxJoints);
      return 0;
    };
  });

  auto* budget = app.add_subcommand("bus-budget", "Worst-case CAN bus time and load of one node cycle");
  struct Options {
    std::string config;
    std::vector<std::string> sets;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  budget->add_option("--config", o->config, "ROBOT.yaml (default: the project's lwr7); its bus: section and node rate");
  add_set_option(budget, o->sets);
  budget->add_flag("--json", o->json, "print one JSON object");
  budget->callback([o, &action] {
    action = [o] {
      // The config alone, not robot::load_robot: a bus that cannot carry the cycle is what this
      // command shows (its verdict on stderr), where the other commands refuse to run.
      const io::RobotConfig config =
          io::load_robot_config(o->config.empty() ? io::default_robot_config_path() : o->config, o->sets);
      const canbus::Budget b = robot::config_bus_budget(config);
      const robot::BusLoadVerdict verdict = robot::check_bus_load(config, b).verdict;
      if (verdict == robot::BusLoadVerdict::kOverloaded) {
        std::cerr << "flexctl bus-budget: warning: load " << percent(b.load)
                  << ": the node cycle does not fit on this bus; sim, node and virtual-robot refuse this config\n";
      } else if (verdict == robot::BusLoadVerdict::kAboveLimit) {
        std::cerr << "flexctl bus-budget: warning: load " << percent(b.load) << " above bus.load_limit " << percent(b.bus.load_limit)
                  << "\n";
      }
      if (o->json) {
        std::cout << budget_json(b).dump() << "\n";
      } else {
        print_text(b);
      }
      return 0;
    };
  });
}

}  // namespace flex::cli
