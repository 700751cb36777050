// Where the project's data files are (the default robots, the plot script), for a program in a
// build tree, an installed flexctl, or a user's program linked against the installed package.
#pragma once

#include <string>

namespace flex::io {

// The first of: $FLEXJOINT_DATA_DIR; share/flexjoint beside the running program's bin/ (an
// installed flexctl: /usr/bin -> /usr/share/flexjoint); the source tree's file, source_path (a build
// tree); the prefix the build was configured for, then /usr (the Debian package's), each
// share/flexjoint. Returns dir/relative for the first place that has it; source_path if none does
// (its error then names the source tree's file).
std::string data_file(const std::string& relative, const std::string& source_path);

}  // namespace flex::io
