#include "flex/io/data_dir.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace flex::io {

namespace {

bool has(const std::filesystem::path& p) {
  std::error_code ignored;  // unreadable counts as absent: the next place is tried
  return std::filesystem::is_regular_file(p, ignored);
}

std::string& package_data_dir() {
  static std::string dir;
  return dir;
}

}  // namespace

void set_package_data_dir(const std::string& dir) { package_data_dir() = dir; }

std::string data_file(const std::string& relative, const std::string& source_path) {
  namespace fs = std::filesystem;
  if (const char* dir = std::getenv("FLEXJOINT_DATA_DIR"); dir != nullptr && *dir != '\0') {
    if (has(fs::path(dir) / relative)) return (fs::path(dir) / relative).string();
  }
  if (const std::string& dir = package_data_dir(); !dir.empty() && has(fs::path(dir) / relative)) {
    return (fs::path(dir) / relative).string();
  }
  std::error_code no_exe;
  const fs::path exe = fs::read_symlink("/proc/self/exe", no_exe);
  if (!no_exe) {
    const fs::path beside = exe.parent_path().parent_path() / "share" / "flexjoint" / relative;
    if (has(beside)) return beside.string();
  }
  if (has(source_path)) return source_path;
  for (const char* prefix_data : {FLEX_INSTALL_DATADIR, "/usr/share/flexjoint"}) {
    if (has(fs::path(prefix_data) / relative)) return (fs::path(prefix_data) / relative).string();
  }
  return source_path;
}

}  // namespace flex::io
