// Fuzz target: the candump -L log reader (strict and lenient) and the protocol decoder over what
// it reads. Properties: a strict read either succeeds or throws TraceError; every frame read
// formats to a line that reads back to the same frame.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "flex/trace/candump_log.hpp"
#include "flex/trace/decode.hpp"

using namespace flex;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  {
    std::istringstream in(text);
    try {
      trace::read_log(in, "fuzz.log");
    } catch (const trace::TraceError&) {
    }
  }
  std::istringstream in(text);
  const trace::ReadResult r = trace::read_log(in, "fuzz.log", true);
  for (const auto& f : r.frames) {
    const trace::TraceFrame back = trace::parse_line(trace::format_line(f), "fuzz.log", 1);
    if (back.t_ns != f.t_ns || back.id != f.id || back.frame.len != f.frame.len || back.frame.fd != f.frame.fd ||
        back.remote != f.remote || back.error != f.error || back.extended != f.extended || back.iface != f.iface) {
      std::abort();
    }
    for (int i = 0; i < f.frame.len; ++i) {
      if (back.frame.data[i] != f.frame.data[i]) std::abort();
    }
  }
  std::ostringstream csv;
  trace::decode_trace(r.frames, &csv);
  return 0;
}
