// A candump -L log decoded by the protocol into numpy arrays by signal (trace::decode_signals:
// the columns of flexctl trace decode's CSV, without its empty cells).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "flex/trace/decode.hpp"

namespace flex::python {

namespace {

template <typename T>
py::array_t<T> array_of(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::dict summary_dict(const trace::DecodeSummary& s) {
  py::dict d;
  d["frames"] = s.frames;
  d["accepted"] = s.accepted;
  d["rejected"] = s.rejected;
  d["unknown"] = s.unknown;
  d["not_protocol"] = s.not_protocol;
  d["columns"] = s.columns;
  d["unknown_ids"] = s.unknown_ids;
  d["rejected_by_reason"] = s.rejected_by_reason;
  d["accepted_by_frame"] = s.accepted_by_frame;
  return d;
}

}  // namespace

void bind_traces(py::module_& m) {
  m.def(
      "signal_names",
      [](int joints) {
        check_joints(joints, "joints");
        return trace::signal_columns(joints);
      },
      py::arg("joints") = 7, "every signal's name, in the CSV's column order");
  m.def(
      "decode_candump",
      [](const std::string& path, int joints, bool lenient) {
        check_joints(joints, "joints");
        trace::ReadResult log;
        trace::SignalTable table;
        {
          py::gil_scoped_release release;
          log = trace::read_log_file(path, lenient);
          table = trace::decode_signals(log.frames, joints);
        }
        py::dict signals;
        for (std::size_t c = 0; c < table.names.size(); ++c) {
          if (table.values[c].empty()) continue;
          py::dict signal;
          signal["t_ns"] = array_of(table.t_ns[c]);
          signal["t_s"] = array_of(table.t_ns[c]).attr("__truediv__")(1e9);  // correctly rounded below 2^53 ns
          signal["value"] = array_of(table.values[c]);
          signals[py::str(table.names[c])] = signal;
        }
        py::dict out;
        out["signals"] = signals;
        py::dict summary = summary_dict(table.summary);
        summary["skipped_lines"] = log.skipped;
        out["summary"] = summary;
        return out;
      },
      py::arg("path"), py::arg("joints") = 7, py::arg("lenient") = false,
      "{'signals': {name: {'t_ns', 't_s', 'value'}}, 'summary': counts}: every accepted frame's signals in SI units "
      "(names as flexctl trace decode's columns, e.g. state_3.theta); lenient skips malformed lines instead of raising");
}

}  // namespace flex::python
