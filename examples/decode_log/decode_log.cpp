// A candump log decoded by the protocol: every frame checked as the boards and the node check it,
// its signals in SI units as CSV on stdout (t_s, then one column per signal: state_3.theta,
// command.u_5, ...), and what was accepted, rejected or unknown as one JSON line on stderr.
//
//   decode_log CAN.log [--lenient] > signals.csv
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "flex/trace/decode.hpp"

int main(int argc, char** argv) {
  std::string path;
  bool lenient = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--lenient")) lenient = true;  // skip (and count) malformed lines
    else if (path.empty()) path = argv[i];
    else return std::fprintf(stderr, "usage: decode_log CAN.log [--lenient]\n"), 2;
  }
  if (path.empty()) return std::fprintf(stderr, "usage: decode_log CAN.log [--lenient]\n"), 2;
  try {
    const flex::trace::ReadResult log = flex::trace::read_log_file(path, lenient);
    const flex::trace::DecodeSummary s = flex::trace::decode_trace(log.frames, &std::cout);
    std::fprintf(stderr, "{\"frames\":%llu,\"accepted\":%llu,\"rejected\":%llu,\"unknown\":%llu,\"skipped_lines\":%d,\"columns\":%zu}\n",
                 static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.accepted),
                 static_cast<unsigned long long>(s.rejected), static_cast<unsigned long long>(s.unknown), log.skipped, s.columns);
  } catch (const std::exception& e) {
    return std::fprintf(stderr, "decode_log: %s\n", e.what()), 1;
  }
  return 0;
}
