// every_frame_log: a candump -L log on stdout with frames of every layout and every identifier of
// the protocol, encoded by the project's codec (protocol::encode_raw) with pseudo-random values
// inside each signal's range: classic and FD, every CRC, the frames whose CRC sits inside the
// payload. tests/cli/test_dbc_crc_cli.py checks their CRCs against the DBC's comments.
//
//   every_frame_log [FRAMES_PER_IDENTIFIER]
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <iostream>

#include "flex/protocol/messages.hpp"
#include "flex/trace/candump_log.hpp"

using namespace flex;

int main(int argc, char** argv) {
  const int per_id = argc > 1 ? std::atoi(argv[1]) : 8;
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  const auto next = [&x] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  std::int64_t t_ns = 1000000000;
  for (const protocol::Layout* l : protocol::kAllLayouts) {
    for (int i = 1; i <= protocol::instances(*l, protocol::kMaxJoints); ++i) {
      for (int k = 0; k < per_id; ++k) {
        std::int32_t raw[protocol::kMaxSignals] = {};
        for (int s = 0; s < l->signal_count; ++s) {
          const protocol::Signal& sig = l->signals[s];
          if (sig.is_float) {
            raw[s] = std::bit_cast<std::int32_t>(static_cast<float>(static_cast<double>(next() % 2000001) / 1000.0 - 1000.0));
          } else {
            const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(sig.max_raw) - sig.min_raw) + 1;
            raw[s] = static_cast<std::int32_t>(sig.min_raw + static_cast<std::int64_t>(next() % span));
          }
        }
        raw[l->counter] = k % (1 << l->signals[l->counter].length);
        protocol::CanFrame f;
        if (!protocol::encode_raw(*l, i, raw, f)) {
          std::cerr << "every_frame_log: " << l->name << " " << i << ": encode_raw refused\n";
          return 1;
        }
        std::cout << trace::format_line(trace::from_frame(f, t_ns += 1000, "vcan0")) << "\n";
      }
    }
  }
  return 0;
}
