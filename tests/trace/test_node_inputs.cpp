// The node's inputs beside a simulator log (flex/trace/node_inputs.hpp): every field of
// ImpedanceParams written and read back to the same bits, changes recorded only when something
// changed, malformed files refused with the file named.
#include <catch2/catch.hpp>
#include <type_traits>

#include "flex/closedloop/closed_loop.hpp"
#include "flex/control/params_fields.hpp"
#include "flex/io/input_error.hpp"
#include "flex/trace/node_inputs.hpp"

using namespace flex;

namespace {

const robot::Robot& lwr7() {
  static const auto r = robot::load_robot();
  return r;
}

// Every field moved off its designed value by an amount that needs all 53 bits to print.
control::ImpedanceParams changed_everywhere(control::ImpedanceParams p) {
  int k = 0;
  control::for_each_param(
      [&](const char*, auto& field) {
        using T = std::decay_t<decltype(field)>;
        const double bump = 1.0 / 3.0 + 1e-3 * ++k;
        if constexpr (std::is_enum_v<T>) {
          field = static_cast<T>(1 - static_cast<int>(field));
        } else if constexpr (std::is_same_v<T, Eigen::Quaterniond>) {
          field.coeffs() = field.coeffs() * 0.5 + Eigen::Vector4d::Constant(bump);
        } else if constexpr (std::is_base_of_v<Eigen::EigenBase<T>, T>) {
          field.array() += bump;
        } else if constexpr (std::is_same_v<T, int>) {
          field += k;
        } else {
          field += bump;
        }
      },
      p);
  return p;
}

}  // namespace

TEST_CASE("node inputs: every parameter field round-trips through node_inputs.json bit for bit", "[trace]") {
  const control::ImpedanceParams designed = robot::node_params(lwr7());
  const control::ImpedanceParams changed = changed_everywhere(designed);
  trace::NodeInputs inputs;
  inputs.record(0, designed);
  inputs.record(1, designed);  // unchanged: not recorded again
  inputs.record(7, changed);
  REQUIRE(inputs.changes.size() == 2);
  const nlohmann::json text = nlohmann::json::parse(trace::to_json(inputs).dump());
  const trace::NodeInputs back = trace::node_inputs_from_json(text, designed, "test");
  REQUIRE(back.changes.size() == 2);
  CHECK(back.changes[1].cycle == 7);
  CHECK(trace::same_params(back.changes[0].params, designed));
  CHECK(trace::same_params(back.changes[1].params, changed));
  CHECK_FALSE(trace::same_params(back.changes[1].params, designed));
  // Every field differs between the two: a field left out of the list would compare equal.
  int fields = 0, differing = 0;
  control::for_each_param(
      [&](const char*, const auto&, const auto&) { ++fields; },
      designed, changed);
  CHECK(fields == 23);
  control::for_each_param(
      [&](const char* name, const auto& a, const auto& b) {
        INFO(name);
        using T = std::decay_t<decltype(a)>;
        if constexpr (std::is_same_v<T, Eigen::Quaterniond>) {
          differing += a.coeffs() != b.coeffs();
        } else {
          differing += a != b;
        }
      },
      designed, changed);
  CHECK(differing == fields);
  // The params in effect at a cycle: the last change at or before it.
  CHECK(inputs.at(0) == &inputs.changes[0].params);
  CHECK(inputs.at(6) == &inputs.changes[0].params);
  CHECK(inputs.at(7) == &inputs.changes[1].params);
  CHECK(trace::NodeInputs{}.at(3) == nullptr);
}

TEST_CASE("node inputs: a malformed file or another robot's is refused, naming the file", "[trace]") {
  const control::ImpedanceParams designed = robot::node_params(lwr7());
  trace::NodeInputs inputs;
  inputs.record(0, designed);
  const nlohmann::json good = trace::to_json(inputs);
  CHECK_THROWS_WITH(trace::node_inputs_from_json(nlohmann::json::object(), designed, "f.json"),
                    Catch::Contains("f.json: not a node inputs file"));
  nlohmann::json bad = good;
  bad["changes"][0]["params"].erase("stiffness");
  CHECK_THROWS_WITH(trace::node_inputs_from_json(bad, designed, "f.json"), Catch::Contains("f.json: changes[0]: no 'stiffness'"));
  bad = good;
  bad["changes"][0]["params"]["torque_limit_Nm"] = {1.0, 2.0};
  CHECK_THROWS_WITH(trace::node_inputs_from_json(bad, designed, "f.json"),
                    Catch::Contains("'torque_limit_Nm' must hold 7 numbers (the robot's size)"));
  bad = good;
  bad["changes"][0]["params"]["mode"] = 7;
  CHECK_THROWS_WITH(trace::node_inputs_from_json(bad, designed, "f.json"), Catch::Contains("'mode' must be a whole number from 0 to 1"));
  bad = good;
  bad["changes"][0]["params"]["gravity_max_iterations"] = 1e300;
  CHECK_THROWS_WITH(trace::node_inputs_from_json(bad, designed, "f.json"), Catch::Contains("'gravity_max_iterations' must be a whole number"));
  bad = good;
  bad["format"] = 3;
  CHECK_THROWS_WITH(trace::node_inputs_from_json(bad, designed, "f.json"), Catch::Contains("not a node inputs file"));
  bad = good;
  bad["changes"].push_back(good["changes"][0]);
  CHECK_THROWS_WITH(trace::node_inputs_from_json(bad, designed, "f.json"), Catch::Contains("cycles must ascend"));
  CHECK_THROWS_AS(trace::read_node_inputs("/nonexistent/node_inputs.json", designed), io::InputError);
}
