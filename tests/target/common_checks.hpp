// Unit checks of common/ that run on the target as well as on the host (the same source, built
// twice): fixed point, CRCs, the protocol's encode/decode and rejections, deterministic math.
// No framework: a check reports its expression and line through the platform's print().
#pragma once

namespace flex::target_tests {

using Print = void (*)(const char* text);

// Runs every check; returns the number that failed (0: all passed).
int run_common_checks(Print print);

}  // namespace flex::target_tests
