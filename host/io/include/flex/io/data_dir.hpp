// Where the project's data files are (the default robots, the plot script), for a program in a
// build tree, an installed flexctl, or a user's program linked against the installed package.
#pragma once

#include <string>

namespace flex::io {

// The first of: $FLEXJOINT_DATA_DIR; the package data folder a host program set (the Python
// module: its prefix's share/flexjoint); share/flexjoint beside the running program's bin/ (an
// installed flexctl: /usr/bin -> /usr/share/flexjoint); the source tree's file, source_path (a build
// tree); the prefix the build was configured for, then /usr (the Debian package's), each
// share/flexjoint. Returns dir/relative for the first place that has it; source_path if none does
// (its error then names the source tree's file).
std::string data_file(const std::string& relative, const std::string& source_path);

// Sets that folder (not thread-safe against a concurrent data_file: call it once, at start-up).
void set_package_data_dir(const std::string& dir);

}  // namespace flex::io
