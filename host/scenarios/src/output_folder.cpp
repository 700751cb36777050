// What a run of flexctl sim writes into its folder, and what --force may remove of it.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <set>

#include "flex/scenarios/scenario.hpp"

namespace flex::scenarios {

namespace fs = std::filesystem;

std::vector<std::string> sorted_entries(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

bool written_by_a_run(const std::string& file_name) {
  std::string name = file_name;
  // An atomic writer's temporary: NAME.tmp- and 6 letters or digits (io::AtomicFile).
  const std::size_t tmp = name.rfind(".tmp-");
  if (tmp != std::string::npos && name.size() == tmp + 11 &&
      std::all_of(name.begin() + static_cast<std::ptrdiff_t>(tmp + 5), name.end(), [](unsigned char c) { return std::isalnum(c) != 0; })) {
    name.resize(tmp);
  }
  // Keep in step with the plot script's savefig names (tools/plots/plot_sim.py).
  static const std::set<std::string> kFixed{"trace.csv",          "summary.json",         "can.log",     "node_inputs.json", "overview.png",
                                            "force_position_x.png", "force_position_y.png", "impact_z.png"};
  if (kFixed.count(name) != 0) return true;
  // can_N.log: the logs of a multi-run scenario before runs/NAME/ (a folder of an older version).
  return name.size() > 8 && name.starts_with("can_") && name.ends_with(".log") &&
         std::all_of(name.begin() + 4, name.end() - 4, [](unsigned char c) { return std::isdigit(c) != 0; });
}

namespace {


bool is_file(const fs::path& p) { return fs::is_regular_file(fs::symlink_status(p)); }
bool is_folder(const fs::path& p) { return fs::is_directory(fs::symlink_status(p)); }

// Removes the run's files from `dir` (relative name `prefix`); true if `dir` is then empty.
bool clear_files(const fs::path& dir, const std::string& prefix, ClearedFolder& out) {
  bool empty = true;
  for (const std::string& name : sorted_entries(dir)) {
    const fs::path path = dir / name;
    if (is_file(path) && written_by_a_run(name)) {
      fs::remove(path);
      out.removed.push_back(prefix + name);
    } else if (prefix.empty() && name == "runs" && is_folder(path)) {
      // runs/NAME/: each run's folder, removed once nothing else is left in it.
      bool runs_empty = true;
      for (const std::string& run : sorted_entries(path)) {
        const fs::path run_dir = path / run;
        const bool gone = is_folder(run_dir) && clear_files(run_dir, "runs/" + run + "/", out);
        if (gone) {
          fs::remove(run_dir);
        } else {
          runs_empty = false;
          if (!is_folder(run_dir)) out.kept.push_back("runs/" + run);
        }
      }
      if (runs_empty) {
        fs::remove(path);
      } else {
        empty = false;
      }
    } else {
      out.kept.push_back(prefix + name);
      empty = false;
    }
  }
  return empty;
}

}  // namespace

bool holds_a_run(const std::string& dir) {
  std::ifstream in(fs::path(dir) / "summary.json");
  if (!in) return false;
  const nlohmann::json summary = nlohmann::json::parse(in, nullptr, false);
  return summary.is_object() && summary.contains("scenario") && summary.contains("robot") && summary.contains("loop");
}

ClearedFolder clear_previous_run(const std::string& dir) {
  ClearedFolder out;
  // The folder itself may be a link to it; what is inside is judged without following links.
  if (fs::is_directory(dir)) clear_files(dir, "", out);
  return out;
}

}  // namespace flex::scenarios
