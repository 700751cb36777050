#include "flex/scenarios/scenario_file.hpp"

#include <filesystem>

#include "flex/io/input_error.hpp"
#include "flex/io/yaml_fields.hpp"

namespace flex::scenarios {


namespace {

ScenarioFile read_scenario_yaml(const std::string& path) {
  const YAML::Node root = io::load_yaml_text(io::read_text_file(path), path);
  io::check_keys(root, path, "",
                 {"scenario", "config", "plant_steps_per_tick", "transport_delay_cycles", "sensors", "seed",
                  "velocity_cutoff_hz", "torque_feedback", "motor_friction", "transport", "bus_loss_probability",
                  "bus_corruption_probability"},
                 {"scenario"});
  ScenarioFile s;
  s.scenario = io::string_at(root, "scenario", path, "");
  if (root["config"]) {
    const std::filesystem::path c = io::string_at(root, "config", path, "");
    s.config = (c.is_absolute() ? c : std::filesystem::path(path).parent_path() / c).string();
  }
  const auto whole = [&](const char* key, int lo, int hi) {
    const double v = io::number_at(root, key, path, "");
    if (v < lo || v > hi || v != static_cast<int>(v)) {  // the range first: casting 1e300 to int is undefined
      throw io::InputError(path, io::line_of(root[key]), std::string("'") + key + "' must be a whole number from " +
                                                             std::to_string(lo) + " to " + std::to_string(hi));
    }
    return static_cast<int>(v);
  };
  if (root["plant_steps_per_tick"]) s.options.plant_steps_per_tick = whole("plant_steps_per_tick", 1, 64);
  if (root["transport_delay_cycles"]) s.options.transport_delay_cycles = whole("transport_delay_cycles", 0, 50);
  if (root["seed"]) s.options.seed = static_cast<std::uint64_t>(whole("seed", 0, 1 << 30));
  if (root["velocity_cutoff_hz"]) {
    s.options.velocity_cutoff_hz = io::number_at(root, "velocity_cutoff_hz", path, "");
    if (!(s.options.velocity_cutoff_hz > 0.0)) {
      throw io::InputError(path, io::line_of(root["velocity_cutoff_hz"]), "'velocity_cutoff_hz' must be > 0");
    }
  }
  if (root["transport"]) {
    const std::string v = io::string_at(root, "transport", path, "");
    if (v != "direct" && v != "can") throw io::InputError(path, io::line_of(root["transport"]), "'transport' must be direct or can");
    s.options.can_bus = v == "can";
  }
  const auto probability = [&](const char* key, double& out) {
    if (!root[key]) return;
    out = io::number_at(root, key, path, "");
    if (!(out >= 0.0 && out <= 1.0)) throw io::InputError(path, io::line_of(root[key]), std::string("'") + key + "' must be in [0, 1]");
  };
  probability("bus_loss_probability", s.options.bus.loss_probability);
  probability("bus_corruption_probability", s.options.bus.corruption_probability);
  if (root["sensors"]) {
    const std::string v = io::string_at(root, "sensors", path, "");
    if (v != "ideal" && v != "modeled") throw io::InputError(path, io::line_of(root["sensors"]), "'sensors' must be ideal or modeled");
    s.options.ideal_sensors = v == "ideal";
  }
  const auto flag = [&](const char* key, bool& out) {
    if (!root[key]) return;
    const std::string v = io::string_at(root, key, path, "");
    if (v != "true" && v != "false") throw io::InputError(path, io::line_of(root[key]), std::string("'") + key + "' must be true or false");
    out = v == "true";
  };
  flag("torque_feedback", s.options.torque_feedback);
  flag("motor_friction", s.options.motor_friction);
  return s;
}

}  // namespace

// Only InputErrors with the file's name out of it, whatever yaml-cpp throws.
ScenarioFile read_scenario_file(const std::string& path) {
  return io::read_guarded(path, [&] { return read_scenario_yaml(path); });
}

}  // namespace flex::scenarios
