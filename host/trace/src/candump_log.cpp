#include "flex/trace/candump_log.hpp"

#include <cstdio>
#include <fstream>

namespace flex::trace {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// can-utils writes an error frame as an 8-digit identifier with CAN_ERR_FLAG set.
constexpr std::uint32_t kErrFlag = 0x20000000u;

std::int64_t parse_timestamp(const std::string& s, const std::string& file, int line) {
  if (s.size() < 3 || s.front() != '(' || s.back() != ')') throw TraceError(file, line, "timestamp must be (SECONDS.FRACTION)");
  const std::string body = s.substr(1, s.size() - 2);
  const auto dot = body.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == body.size()) {
    throw TraceError(file, line, "timestamp must be (SECONDS.FRACTION)");
  }
  // Seconds up to 9e9 (year 2255): t_ns = sec * 1e9 + ns stays inside int64.
  constexpr std::int64_t kMaxSeconds = 9000000000LL;
  std::int64_t sec = 0;
  for (std::size_t i = 0; i < dot; ++i) {
    if (body[i] < '0' || body[i] > '9') throw TraceError(file, line, "bad timestamp seconds");
    sec = sec * 10 + (body[i] - '0');
    if (sec > kMaxSeconds) throw TraceError(file, line, "timestamp seconds beyond 9e9");
  }
  std::int64_t ns = 0;
  int digits = 0;
  for (std::size_t i = dot + 1; i < body.size(); ++i) {
    if (body[i] < '0' || body[i] > '9') throw TraceError(file, line, "bad timestamp fraction");
    if (digits < 9) {
      ns = ns * 10 + (body[i] - '0');
      ++digits;
    }
  }
  for (; digits < 9; ++digits) ns *= 10;
  return sec * 1000000000LL + ns;
}

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

}  // namespace

TraceFrame parse_line(const std::string& text, const std::string& file, int line) {
  const auto tokens = split_ws(text);
  if (tokens.size() != 3 && !(tokens.size() == 4 && (tokens[3] == "R" || tokens[3] == "T"))) {
    throw TraceError(file, line, "expected '(SECONDS.FRACTION) IFACE ID#DATA', got '" + text + "'");
  }
  TraceFrame f;
  f.t_ns = parse_timestamp(tokens[0], file, line);
  f.iface = tokens[1];
  const std::string& fr = tokens[2];
  const auto hash = fr.find('#');
  if (hash == std::string::npos) throw TraceError(file, line, "frame must be ID#DATA or ID##FLAGSDATA");
  const std::string id_text = fr.substr(0, hash);
  if (id_text.size() != 3 && id_text.size() != 8) throw TraceError(file, line, "identifier must have 3 or 8 hex digits");
  std::uint32_t id = 0;
  for (const char c : id_text) {
    const int v = hex_value(c);
    if (v < 0) throw TraceError(file, line, "identifier is not hexadecimal: " + id_text);
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  f.extended = id_text.size() == 8;
  if (!f.extended && id > 0x7FFu) throw TraceError(file, line, "an 11-bit identifier above 7FF: " + id_text);
  f.error = (id & kErrFlag) != 0;
  f.id = id & (f.extended ? 0x1FFFFFFFu : 0x7FFu);
  std::size_t pos = hash + 1;
  if (pos < fr.size() && fr[pos] == '#') {  // CAN FD
    f.frame.fd = true;
    ++pos;
    // One hex digit: 1 BRS, 2 ESI, 4 FDF (newer kernels set it on every FD frame; implied here).
    const int flags = pos < fr.size() ? hex_value(fr[pos]) : -1;
    if (flags < 0 || (flags & 8) != 0) throw TraceError(file, line, "CAN FD flags must be one hex digit of BRS 1, ESI 2, FDF 4");
    f.frame.brs = (flags & 1) != 0;
    f.esi = (flags & 2) != 0;
    ++pos;
  } else if (pos < fr.size() && (fr[pos] == 'R' || fr[pos] == 'r')) {
    f.remote = true;
    if (pos + 1 < fr.size()) {
      const int dlc = hex_value(fr[pos + 1]);
      if (dlc < 0 || dlc > 8 || pos + 2 != fr.size()) throw TraceError(file, line, "bad remote-frame DLC");
      f.remote_dlc = dlc;
    }
    f.frame.id = f.id;
    return f;
  }
  int len = 0;
  while (pos < fr.size()) {
    if (fr[pos] == '.') {
      ++pos;
      continue;
    }
    if (pos + 1 >= fr.size()) throw TraceError(file, line, "odd number of hex digits in the data");
    const int hi = hex_value(fr[pos]), lo = hex_value(fr[pos + 1]);
    if (hi < 0 || lo < 0) throw TraceError(file, line, "data is not hexadecimal");
    if (len >= protocol::kMaxPayload || (!f.frame.fd && len >= 8)) throw TraceError(file, line, "too many data bytes");
    f.frame.data[len++] = static_cast<std::uint8_t>(hi * 16 + lo);
    pos += 2;
  }
  if (!protocol::valid_length(f.frame.fd, len)) {
    throw TraceError(file, line, "a CAN FD payload of " + std::to_string(len) + " bytes (no DLC has it)");
  }
  f.frame.len = static_cast<std::uint8_t>(len);
  f.frame.id = f.id;
  return f;
}

namespace {

// n as exactly `digits` decimal digits (leading zeros), appended.
void append_decimal(std::string& out, std::uint64_t n, int digits) {
  char buf[20];
  for (int k = digits - 1; k >= 0; --k) {
    buf[k] = static_cast<char>('0' + n % 10);
    n /= 10;
  }
  out.append(buf, static_cast<std::size_t>(digits));
}

void append_hex(std::string& out, std::uint32_t v, int digits) {
  static const char* kHex = "0123456789ABCDEF";
  for (int k = digits - 1; k >= 0; --k) out += kHex[(v >> (4 * k)) & 15u];
}

}  // namespace

void append_line(std::string& out, const TraceFrame& f) {
  const std::int64_t sec = f.t_ns / 1000000000LL, ns = f.t_ns % 1000000000LL;
  // candump -L's own "(%010lu.%06lu)"; 9 decimals only for a time that has nanoseconds (read from
  // another tool's log), so that nothing is lost. Hand-formatted: the simulator logs every frame.
  out += '(';
  if (sec >= 0 && ns >= 0) {
    int digits = 10;  // at least 10, as %010lld
    for (std::uint64_t rest = static_cast<std::uint64_t>(sec) / 10000000000ULL; rest > 0; rest /= 10) ++digits;
    append_decimal(out, static_cast<std::uint64_t>(sec), digits);
    out += '.';
    if (ns % 1000 == 0) {
      append_decimal(out, static_cast<std::uint64_t>(ns / 1000), 6);
    } else {
      append_decimal(out, static_cast<std::uint64_t>(ns), 9);
    }
  } else {  // before the epoch: never written by this project, kept readable
    char ts[48];
    std::snprintf(ts, sizeof ts, "%010lld.%09lld", static_cast<long long>(sec), static_cast<long long>(ns));
    out += ts;
  }
  out += ") ";
  out += f.iface;
  out += ' ';
  const std::uint32_t wire_id = f.id | (f.error ? kErrFlag : 0u);
  append_hex(out, wire_id, f.extended || f.error ? 8 : 3);
  out += '#';
  if (f.remote) {
    out += 'R';
    if (f.remote_dlc > 0) out += static_cast<char>('0' + f.remote_dlc);
    return;
  }
  if (f.frame.fd) {
    out += '#';
    append_hex(out, (f.frame.brs ? 1u : 0u) | (f.esi ? 2u : 0u), 1);
  }
  for (int i = 0; i < f.frame.len; ++i) append_hex(out, f.frame.data[i], 2);
}

std::string format_line(const TraceFrame& f) {
  std::string s;
  append_line(s, f);
  return s;
}

ReadResult read_log(std::istream& in, const std::string& file, bool lenient) {
  ReadResult r;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      r.frames.push_back(parse_line(text, file, line));
    } catch (const TraceError&) {
      if (!lenient) throw;
      ++r.skipped;
      if (r.skipped_lines.size() < 100) r.skipped_lines.push_back(line);
    }
  }
  return r;
}

ReadResult read_log_file(const std::string& path, bool lenient) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TraceError(path, 0, "cannot open the trace for reading");
  return read_log(in, path, lenient);
}

TraceFrame from_frame(const protocol::CanFrame& f, std::int64_t t_ns, const std::string& iface) {
  TraceFrame t;
  t.t_ns = t_ns;
  t.iface = iface;
  t.id = f.id;
  t.frame = f;
  return t;
}

}  // namespace flex::trace
