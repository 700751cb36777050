// The default robot.yaml as lines, to edit in a test and write to a temporary file: its URDF path
// made absolute (the copy lives elsewhere), and a finder that gives the 1-based line number a
// message must name, so that a test states "the line where the problem is", not a number that
// shifts when robot.yaml's comments change.
#pragma once

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "flex/io/robot_config.hpp"

namespace flex::test {

struct RobotYamlLines {
  std::vector<std::string> lines;

  // The 1-based number of the nth (from 1) line starting with `start`; fails the test if none.
  int find(const std::string& start, int nth = 1) const {
    int seen = 0;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].rfind(start, 0) == 0 && ++seen == nth) return static_cast<int>(i) + 1;
    }
    FAIL("robot.yaml has no line " << nth << " starting with '" << start << "'");
    return 0;
  }
  std::string& at(int line_number) { return lines[static_cast<std::size_t>(line_number - 1)]; }

  // Writes the lines to TMP/flex_robot_NAME_PID.yaml (the process id: test processes run side by
  // side), removed when the process ends; returns its path.
  std::string write(const std::string& name) const {
    const std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("flex_robot_" + name + "_" + std::to_string(::getpid()) + ".yaml");
    {
      std::ofstream out(path);
      for (const auto& line : lines) out << line << "\n";
    }
    written().paths.push_back(path);
    return path.string();
  }

 private:
  struct Written {
    std::vector<std::filesystem::path> paths;
    Written() = default;
    Written(const Written&) = delete;
    Written& operator=(const Written&) = delete;
    ~Written() {
      std::error_code ignored;
      for (const auto& p : paths) std::filesystem::remove(p, ignored);
    }
  };
  static Written& written() {
    static Written w;
    return w;
  }
};

inline RobotYamlLines default_robot_yaml() {
  const std::filesystem::path path = flex::io::default_robot_config_path();
  std::ifstream in(path);
  RobotYamlLines y;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("  urdf:", 0) == 0) line = "  urdf: " + (path.parent_path() / "lwr7.urdf").string();
    y.lines.push_back(line);
  }
  REQUIRE(y.lines.size() > 100);
  return y;
}

}  // namespace flex::test
