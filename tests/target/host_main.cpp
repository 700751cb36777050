// The target checks of common/ on the host (the same source as on the M4).
#include <cstdio>

#include "common_checks.hpp"

int main() {
  const int failed = flex::target_tests::run_common_checks([](const char* t) { std::fputs(t, stdout); });
  std::printf("common checks on the host: %s\n", failed == 0 ? "all passed" : "FAILED");
  return failed == 0 ? 0 : 1;
}
