#include "flex/trace/node_inputs.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "flex/control/params_fields.hpp"
#include "flex/io/input_error.hpp"

namespace flex::trace {

namespace {

constexpr const char* kFormat = "flexjoint node inputs 1";

template <typename T>
constexpr bool is_eigen_v = std::is_base_of_v<Eigen::EigenBase<T>, T>;

// Field by field: enums as their number, vectors and matrices as row-major lists, the orientation
// as w x y z.
struct Writer {
  nlohmann::json& out;
  template <typename T>
  void operator()(const char* name, const T& v) const {
    if constexpr (std::is_enum_v<T>) {
      out[name] = static_cast<int>(v);
    } else if constexpr (std::is_same_v<T, Eigen::Quaterniond>) {
      out[name] = {v.w(), v.x(), v.y(), v.z()};
    } else if constexpr (is_eigen_v<T>) {
      nlohmann::json values = nlohmann::json::array();
      for (Eigen::Index r = 0; r < v.rows(); ++r) {
        for (Eigen::Index c = 0; c < v.cols(); ++c) values.push_back(v(r, c));
      }
      out[name] = values;
    } else {
      out[name] = v;
    }
  }
};

struct Reader {
  const nlohmann::json& in;
  const std::string& where;
  const nlohmann::json& field(const char* name) const {
    if (!in.contains(name)) throw io::InputError(where + ": no '" + name + "'");
    return in.at(name);
  }
  double number(const nlohmann::json& v, const char* name) const {
    if (!v.is_number()) throw io::InputError(where + ": '" + name + "' must hold numbers");
    return v.get<double>();
  }
  // A whole number in [lo, hi], checked before any conversion (a cast of 1e300 is undefined).
  int whole(const nlohmann::json& v, const char* name, int lo, int hi) const {
    if (!v.is_number_integer() || v.get<std::int64_t>() < lo || v.get<std::int64_t>() > hi) {
      throw io::InputError(where + ": '" + name + "' must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi));
    }
    return static_cast<int>(v.get<std::int64_t>());
  }
  template <typename T>
  void operator()(const char* name, T& v) const {
    const nlohmann::json& j = field(name);
    if constexpr (std::is_enum_v<T>) {
      v = static_cast<T>(whole(j, name, 0, 1));  // every enum of ImpedanceParams has the values 0 and 1
    } else if constexpr (std::is_same_v<T, Eigen::Quaterniond>) {
      if (!j.is_array() || j.size() != 4) throw io::InputError(where + ": '" + name + "' must be [w, x, y, z]");
      v = Eigen::Quaterniond(number(j[0], name), number(j[1], name), number(j[2], name), number(j[3], name));
    } else if constexpr (is_eigen_v<T>) {
      // The shape is the robot's (v comes sized from `shape`).
      if (!j.is_array() || j.size() != static_cast<std::size_t>(v.size())) {
        throw io::InputError(where + ": '" + name + "' must hold " + std::to_string(v.size()) + " numbers (the robot's size)");
      }
      std::size_t k = 0;
      for (Eigen::Index r = 0; r < v.rows(); ++r) {
        for (Eigen::Index c = 0; c < v.cols(); ++c) v(r, c) = number(j[k++], name);
      }
    } else if constexpr (std::is_same_v<T, int>) {
      v = whole(j, name, 0, 1 << 30);
    } else {
      v = number(j, name);
    }
  }
};

// Bitwise: a recorded -0.0 or NaN is a change too.
template <typename T>
bool same_bits(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, Eigen::Quaterniond>) {
    return std::memcmp(a.coeffs().data(), b.coeffs().data(), 4 * sizeof(double)) == 0;
  } else if constexpr (is_eigen_v<T>) {
    return a.rows() == b.rows() && a.cols() == b.cols() &&
           std::memcmp(a.data(), b.data(), static_cast<std::size_t>(a.size()) * sizeof(typename T::Scalar)) == 0;
  } else {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
  }
}

// for_each_param lists every field: a new one changes the size (update params_fields.hpp, then this
// size, measured on x86-64).
static_assert(sizeof(void*) != 8 || sizeof(control::ImpedanceParams) == 2464, "a field of ImpedanceParams is not in params_fields.hpp?");

}  // namespace

bool same_params(const control::ImpedanceParams& a, const control::ImpedanceParams& b) {
  bool same = true;
  control::for_each_param([&](const char*, const auto& x, const auto& y) { same = same && same_bits(x, y); }, a, b);
  return same;
}

void NodeInputs::record(std::uint64_t cycle, const control::ImpedanceParams& params) {
  if (!changes.empty() && same_params(changes.back().params, params)) return;
  if (!changes.empty() && changes.back().cycle == cycle) {
    changes.back().params = params;
    return;
  }
  changes.push_back({cycle, params});
}

const control::ImpedanceParams* NodeInputs::at(std::uint64_t cycle) const {
  // The last change at or before `cycle` (changes ascend; a replay asks once per cycle).
  const auto after = std::upper_bound(changes.begin(), changes.end(), cycle,
                                      [](std::uint64_t k, const NodeInputChange& c) { return k < c.cycle; });
  return after == changes.begin() ? nullptr : &std::prev(after)->params;
}

nlohmann::json to_json(const NodeInputs& inputs) {
  nlohmann::json changes = nlohmann::json::array();
  for (const auto& c : inputs.changes) {
    nlohmann::json params = nlohmann::json::object();
    control::for_each_param(Writer{params}, c.params);
    changes.push_back({{"cycle", c.cycle}, {"params", params}});
  }
  nlohmann::json out = {{"format", kFormat}, {"changes", changes}};
  if (!inputs.boards.empty()) {
    nlohmann::json boards = nlohmann::json::array();
    for (const TorqueLoopParams& p : inputs.boards) {
      nlohmann::json b = nlohmann::json::object();
      for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) b[f.key] = p.*f.member;
      boards.push_back(b);
    }
    out["boards"] = boards;
  }
  return out;
}

NodeInputs node_inputs_from_json(const nlohmann::json& j, const control::ImpedanceParams& shape, const std::string& source) {
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() || j["format"].get<std::string>() != kFormat) {
    throw io::InputError(source + ": not a node inputs file (\"format\": \"" + kFormat + "\")");
  }
  if (!j.contains("changes") || !j["changes"].is_array()) throw io::InputError(source + ": no \"changes\" list");
  NodeInputs inputs;
  for (std::size_t k = 0; k < j["changes"].size(); ++k) {
    const nlohmann::json& c = j["changes"][k];
    const std::string where = source + ": changes[" + std::to_string(k) + "]";
    if (!c.is_object() || !c.contains("cycle") || !c["cycle"].is_number_unsigned() || !c.contains("params") || !c["params"].is_object()) {
      throw io::InputError(where + ": needs \"cycle\" (a whole number >= 0) and \"params\"");
    }
    NodeInputChange change{c["cycle"].get<std::uint64_t>(), shape};
    if (!inputs.changes.empty() && change.cycle <= inputs.changes.back().cycle) throw io::InputError(where + ": cycles must ascend");
    control::for_each_param(Reader{c["params"], where}, change.params);
    inputs.changes.push_back(std::move(change));
  }
  if (j.contains("boards")) {
    if (!j["boards"].is_array()) throw io::InputError(source + ": \"boards\" must be a list (one set per joint)");
    for (std::size_t k = 0; k < j["boards"].size(); ++k) {
      const std::string where = source + ": boards[" + std::to_string(k) + "]";
      const nlohmann::json& b = j["boards"][k];
      if (!b.is_object()) throw io::InputError(where + ": must be an object of torque-loop parameters");
      const Reader read{b, where};
      TorqueLoopParams p;
      for (const TorqueLoopFieldInfo& f : kTorqueLoopFields) p.*f.member = read.number(read.field(f.key), f.key);
      inputs.boards.push_back(p);
    }
  }
  return inputs;
}

NodeInputs read_node_inputs(const std::string& path, const control::ImpedanceParams& shape) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path + ": cannot read");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw io::InputError(path + ": not JSON: " + e.what());
  }
  return node_inputs_from_json(j, shape, path);
}

}  // namespace flex::trace
