// CAN traces in the candump -L format (can-utils' log file, which canplayer replays and python-can
// reads and writes): one frame per line,
//   (SECONDS.FRACTION) IFACE ID#DATA            classic; ID 3 hex digits (11 bit) or 8 (29 bit)
//   (SECONDS.FRACTION) IFACE ID##FDATA          CAN FD; F one hex flag digit (1 BRS, 2 ESI, 4 FDF)
//   (SECONDS.FRACTION) IFACE ID#R[DLC]          remote request
// DATA is hex byte pairs (dots between bytes allowed); a trailing direction token R or T
// (python-can) is accepted. Timestamps are kept exactly in nanoseconds; written as candump -L
// writes them, "(%010lu.%06lu)" (microseconds, as the kernel's SO_TIMESTAMP gives them), with 9
// decimals only when they carry more.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "flex/io/input_error.hpp"
#include "flex/protocol/can_frame.hpp"

namespace flex::trace {

struct TraceFrame {
  std::int64_t t_ns = 0;          // timestamp (the log's clock, usually CLOCK_REALTIME)
  std::string iface;
  std::uint32_t id = 0;           // without flags
  bool extended = false, remote = false, error = false, esi = false;
  int remote_dlc = 0;
  protocol::CanFrame frame;       // id (11 bit only meaningful if !extended), len, fd, brs, data
  double t_s() const { return 1e-9 * static_cast<double>(t_ns); }
};

// A malformed line: what and where (1-based line number; 0: the file as a whole, e.g. unreadable).
// An io::InputError like every loader's error ("FILE:LINE: problem"), so a caller needs one catch.
class TraceError : public io::InputError {
 public:
  TraceError(const std::string& file, int line, const std::string& what) : io::InputError(file, line, what), line_(line) {}
  int line() const { return line_; }

 private:
  int line_;
};

// Parses one line (without its newline); throws TraceError (with `file` and `line`).
TraceFrame parse_line(const std::string& text, const std::string& file, int line);
// The line for a frame, without newline.
std::string format_line(const TraceFrame& f);
void append_line(std::string& out, const TraceFrame& f);  // the same line, appended to out (no newline)

struct ReadResult {
  std::vector<TraceFrame> frames;
  int skipped = 0;              // lenient: malformed lines skipped
  std::vector<int> skipped_lines;  // their numbers (the first 100)
};
// Reads a whole log. Strict: the first malformed line throws TraceError. Lenient: skipped, counted.
ReadResult read_log(std::istream& in, const std::string& file, bool lenient = false);
ReadResult read_log_file(const std::string& path, bool lenient = false);  // TraceError (line 0) if unreadable

// A frame on the wire -> TraceFrame (classic or FD, 11-bit).
TraceFrame from_frame(const protocol::CanFrame& f, std::int64_t t_ns, const std::string& iface);

}  // namespace flex::trace
