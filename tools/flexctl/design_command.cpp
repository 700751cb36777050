#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "flex/scenarios/design_report.hpp"

namespace flex::cli {

namespace {

// Text for a reader: 6 significant digits, and a matrix entry below 1e-12 of the matrix's largest
// printed as 0 (rounding noise of the design's arithmetic, e.g. -5.8e-13 beside 6424). The JSON
// keeps every value as computed.
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v == 0.0 ? 0.0 : v);  // no "-0"
  return buf;
}

std::string numbers(const nlohmann::json& values) {
  std::string text;
  for (const auto& v : values) text += (text.empty() ? "" : ", ") + number(v.get<double>());
  return "[" + text + "]";
}

void print_matrix(const std::string& title, const nlohmann::json& rows) {
  double largest = 0.0;
  for (const auto& row : rows) {
    for (const auto& v : row) largest = std::max(largest, std::abs(v.get<double>()));
  }
  std::cout << title << ":\n";
  for (const auto& row : rows) {
    std::cout << " ";
    for (const auto& v : row) {
      const double x = v.get<double>();
      std::cout << std::setw(13) << number(std::abs(x) < 1e-12 * largest ? 0.0 : x);
    }
    std::cout << "\n";
  }
}

void print_text(const nlohmann::json& r) {
  std::cout << "robot " << r["robot"].get<std::string>() << " at theta_0 = " << numbers(r["equilibrium_rad"]) << " rad\n";
  print_matrix("requested link-side stiffness K_ex (N/m, Nm/rad)", r["requested_link_stiffness"]);
  print_matrix("K_x realizing it, eq. (27)", r["cartesian_stiffness_Kx"]);
  print_matrix("link-side stiffness if K_x = K_ex, eq. (26)", r["predicted_link_stiffness_without_correction"]);
  print_matrix("Cartesian mass Lambda(theta_0)", r["cartesian_mass_Lambda"]);
  for (const auto& [name, d] : r["designs"].items()) {
    print_matrix("D_x, " + name, d["damping_Dx"]);
    std::cout << "  damping ratios of the linearized loop (29): " << numbers(d["damping_ratios"]) << "\n";
    std::cout << "  condition (18) margin: " << number(d["condition18_margin_Nms_per_rad"].get<double>()) << " Nms/rad\n";
  }
  const auto& a = r["applied_in_loop"];
  const bool corrected = a["corrected_for_delays"].get<bool>();
  const int cycles = a["transport_delay_cycles"].get<int>();
  std::cout << "in the simulated loop (" << cycles << (cycles == 1 ? " cycle" : " cycles") << " of transport): theta reaches u "
            << number(a["position_delay_s"].get<double>() * 1e3) << " ms late on x~, " << number(a["velocity_delay_s"].get<double>() * 1e3)
            << " ms on x'; damping_loop_correction: " << a["damping_loop_correction"].get<std::string>()
            << (corrected ? ", so D_x is corrected for these delays" : ", so D_x is (35) as designed, not corrected for them") << ":\n";
  print_matrix("D_x applied", a["damping_Dx"]);
  std::cout << "  condition (18) margin: " << number(a["condition18_margin_Nms_per_rad"].get<double>()) << " Nms/rad\n";
}

}  // namespace

void add_design_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("design", "Stiffness and damping design at the config's equilibrium");
  struct Options {
    std::string config;
    std::vector<std::string> sets;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--config", o->config, "ROBOT.yaml (default: the project's lwr7)");
  add_set_option(cmd, o->sets);
  cmd->add_flag("--json", o->json, "print one JSON object");
  cmd->callback([o, &action] {
    action = [o] {
      const nlohmann::json report = scenarios::design_report(robot::load_robot(o->config, o->sets));
      if (o->json) {
        std::cout << report.dump() << "\n";
      } else {
        print_text(report);
      }
      return 0;
    };
  });
}

}  // namespace flex::cli
