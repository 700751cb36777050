// The atomic writer's file mode: what the umask gives, as a plain open would (issue 19: every
// output was 0600 whatever the umask, mkstemp's mode).
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "flex/io/atomic_file.hpp"
#include "flex/io/input_error.hpp"

namespace fs = std::filesystem;

namespace {

// The umask for one scope, restored after (the process's, so a test sets it alone).
class ScopedUmask {
 public:
  explicit ScopedUmask(mode_t mask) : previous_(::umask(mask)) {}
  ~ScopedUmask() { ::umask(previous_); }
  ScopedUmask(const ScopedUmask&) = delete;
  ScopedUmask& operator=(const ScopedUmask&) = delete;

 private:
  mode_t previous_;
};

mode_t permissions_of(const fs::path& p) {
  struct stat st {};
  REQUIRE(::stat(p.c_str(), &st) == 0);
  return st.st_mode & 07777;
}

}  // namespace

TEST_CASE("AtomicFile: the committed file has the mode the umask gives, new or replacing a file", "[io]") {
  const fs::path dir = fs::temp_directory_path() / ("flex_test_atomic_mode_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const mode_t mask : {mode_t{022}, mode_t{077}, mode_t{002}}) {
    INFO("umask " << std::oct << mask);
    const ScopedUmask scoped(mask);
    const fs::path target = dir / ("out_" + std::to_string(mask) + ".csv");
    for (int round = 0; round < 2; ++round) {  // a new target, then one replaced
      flex::io::AtomicFile file(target.string());
      file.stream() << "t_s\n" << round << "\n";
      file.commit();
      CHECK(permissions_of(target) == (0666 & ~mask));
    }
    std::ifstream in(target);
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    CHECK(row == "1");
  }
  // Nothing but the targets: no temporary left behind.
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 3);
  fs::remove_all(dir);
}

TEST_CASE("AtomicFile: a missing folder is an InputError naming the target and the reason", "[io]") {
  const std::string target = (fs::temp_directory_path() / "flex_no_such_folder" / "sub" / "out.csv").string();
  try {
    flex::io::AtomicFile file(target);
    FAIL("created a file in a missing folder");
  } catch (const flex::io::InputError& e) {
    CHECK(std::string(e.what()) == target + ": cannot create: No such file or directory");
  }
}
