// The E2E receiver's fault model as data: each case a stream of alive counters arriving at one
// AliveCounter (8 or 4 bits, max_gap 2, sync_frames 2, the boards' defaults) and the status each
// must get. One table, checked by the Catch2 tests on the host (tests/unit/test_e2e.cpp, which
// also drives it through the inboxes and a board) and by the target checks on the Cortex-M4
// under QEMU (tests/target/common_checks.cpp). Freestanding: no library headers.
#pragma once

#include <cstdint>

#include "flex/protocol/layout.hpp"

namespace flex::e2e_cases {

using protocol::DecodeStatus;
inline constexpr DecodeStatus O = DecodeStatus::kOk;
inline constexpr DecodeStatus REP = DecodeStatus::kCounterRepeated;
inline constexpr DecodeStatus JUMP = DecodeStatus::kCounterSkipped;
inline constexpr DecodeStatus OLD = DecodeStatus::kCounterStale;
inline constexpr DecodeStatus SYNC = DecodeStatus::kCounterResync;

inline constexpr int kMaxSteps = 48;
struct Step {
  std::uint8_t counter;
  DecodeStatus expected;
};
struct Case {
  const char* fault;   // the AUTOSAR E2E fault it models
  const char* what;    // what the receiver must do
  int bits;            // the counter's width: 8 (FD), 4 (classic command parts)
  int steps;
  Step step[kMaxSteps];
};

// Each stream starts with the synchronizing first frame.
inline constexpr Case kCases[] = {
    {"loss within the gap", "accepted: up to 2 frames lost in a row", 8, 4, {{10, O}, {11, O}, {14, O}, {15, O}}},
    {"repetition", "refused, the stream goes on", 8, 4, {{10, O}, {10, REP}, {10, REP}, {11, O}}},
    {"loss beyond the gap", "refused; trusted again on the 2nd in-order frame after the jump", 8, 5,
     {{10, O}, {14, JUMP}, {15, SYNC}, {16, O}, {17, O}}},
    {"delay", "a frame that arrives after its successor is refused", 8, 4, {{10, O}, {12, O}, {11, OLD}, {13, O}}},
    {"incorrect sequence", "out of order: the older of two swapped frames is refused", 8, 5,
     {{10, O}, {11, O}, {13, O}, {12, OLD}, {14, O}}},
    {"replay (recent)", "counters 50..59 replayed after 99: every one refused, the stream goes on", 8, 13,
     {{99, O}, {50, OLD}, {51, OLD}, {52, OLD}, {53, OLD}, {54, OLD}, {55, OLD}, {56, OLD}, {57, OLD}, {58, OLD}, {59, OLD},
      {100, O}, {101, O}}},
    {"replay interleaved", "a replayed stream between genuine frames never takes over", 8, 9,
     {{99, O}, {20, JUMP}, {100, O}, {21, JUMP}, {101, O}, {22, JUMP}, {102, O}, {23, JUMP}, {103, O}}},
    {"insertion", "a frame out of the stream's window is refused and cannot resynchronize alone", 8, 5,
     {{10, O}, {200, JUMP}, {11, O}, {12, O}, {201, JUMP}}},
    {"stuck sender", "the same frame forever: every repeat refused", 8, 5, {{7, O}, {7, REP}, {7, REP}, {7, REP}, {7, REP}}},
    {"wrap-around", "255 -> 0 is in order", 8, 4, {{254, O}, {255, O}, {0, O}, {2, O}}},
    {"sender restart far behind", "a restarted sender (counters from 0, 100 behind) resynchronizes", 8, 5,
     {{100, O}, {0, JUMP}, {1, SYNC}, {2, O}, {3, O}}},
    {"sender restart near behind", "a restart within the history is refused until it passes the last counter", 8, 6,
     {{3, O}, {0, OLD}, {1, OLD}, {2, OLD}, {3, REP}, {4, O}}},
    {"second jump while resynchronizing", "the candidate restarts", 8, 6, {{10, O}, {20, JUMP}, {30, JUMP}, {31, SYNC}, {32, O}, {33, O}}},
    {"loss within the gap while resynchronizing", "the candidate stream may lose frames too", 8, 4,
     {{10, O}, {20, JUMP}, {22, SYNC}, {24, O}}},
    {"a second jump after a resync frame", "the count starts again with the new candidate", 8, 6,
     {{10, O}, {20, JUMP}, {21, SYNC}, {40, JUMP}, {41, SYNC}, {42, O}}},
    {"history boundary", "64 behind is stale, 65 behind a jump", 8, 3, {{100, O}, {36, OLD}, {35, JUMP}}},
    {"half the range ahead", "a jump, not a repeat (the full 8 bits count)", 8, 2, {{10, O}, {138, JUMP}}},
    {"4-bit: loss within the gap, wrap", "accepted", 4, 3, {{14, O}, {15, O}, {1, O}}},
    {"4-bit: half the range ahead", "a jump (the full 4 bits count)", 4, 2, {{2, O}, {10, JUMP}}},
    {"4-bit: repetition and delay", "refused", 4, 4, {{5, O}, {5, REP}, {4, OLD}, {6, O}}},
    {"4-bit: loss beyond the gap", "refused, then resynchronized", 4, 4, {{5, O}, {10, JUMP}, {11, SYNC}, {12, O}}},
};

}  // namespace flex::e2e_cases
