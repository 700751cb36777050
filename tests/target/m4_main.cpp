// The target checks of common/ on the Cortex-M4 under QEMU (semihosting console and exit code).
#include "common_checks.hpp"
#include "flex/hal/mps2_an386/semihosting.hpp"

int main() {
  const int failed = flex::target_tests::run_common_checks([](const char* t) { flex::hal::mps2::semihost_write0(t); });
  flex::hal::mps2::semihost_write0(failed == 0 ? "common checks on the M4: all passed\n" : "common checks on the M4: FAILED\n");
  return failed == 0 ? 0 : 1;
}
