#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "flex/io/input_error.hpp"
#include "flex/io/robot_config.hpp"
#include "flex/model/algorithms.hpp"
#include "flex/model/urdf_loader.hpp"

using flex::model::parse_urdf;

namespace {

std::string link_xml(const std::string& name, const std::string& inertial) {
  return "<link name=\"" + name + "\">" + inertial + "</link>\n";
}

std::string inertial(double mass = 1.0, const std::string& inertia =
                                            "ixx=\"0.02\" ixy=\"0.001\" ixz=\"0.0005\" iyy=\"0.03\" iyz=\"0.002\" izz=\"0.04\"",
                     const std::string& origin = "<origin xyz=\"0.01 0.02 0.1\" rpy=\"0.1 0.2 0.3\"/>") {
  return "<inertial>" + origin + "<mass value=\"" + std::to_string(mass) + "\"/><inertia " + inertia + "/></inertial>";
}

std::string joint_xml(const std::string& name, const std::string& type, const std::string& parent,
                  const std::string& child, const std::string& axis = "0 0 1",
                  const std::string& origin = "<origin xyz=\"0 0.1 0.3\" rpy=\"0.3 -0.2 0.1\"/>") {
  std::string limits = type == "revolute" || type == "prismatic"
                           ? "<limit lower=\"-2\" upper=\"2\" effort=\"100\" velocity=\"2\"/>"
                           : "";
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/>" + origin + "<axis xyz=\"" + axis + "\"/>" + limits +
         "</joint>\n";
}

std::string robot(const std::string& body) { return "<robot name=\"r\">\n" + body + "</robot>\n"; }

// base - j1 (revolute, general axis) - l1 - j2 (continuous) - l2 - fixed - tool
std::string two_joint_robot() {
  return robot(link_xml("base", "") + joint_xml("j1", "revolute", "base", "l1", "0.3 -0.5 0.8") +
               link_xml("l1", inertial(2.0)) + joint_xml("j2", "continuous", "l1", "l2", "1 0 0") +
               link_xml("l2", inertial(1.5)) + joint_xml("tool_joint", "fixed", "l2", "tool") +
               link_xml("tool", inertial(0.2)));
}

std::string error_of(const std::string& xml, const std::string& base = "", const std::string& tip = "") {
  try {
    parse_urdf(xml, "r.urdf", base, tip);
  } catch (const flex::io::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("URDF: a chain with general axes, continuous and fixed joints loads", "[urdf]") {
  const auto m = parse_urdf(two_joint_robot(), "r.urdf");
  CHECK(m.n == 2);
  CHECK(m.base_link == "base");
  CHECK(m.tip_link == "tool");
  CHECK(m.joint_names == std::vector<std::string>{"j1", "j2"});
  CHECK(m.lower_limit_rad[0] == -2.0);
  CHECK(std::isinf(m.upper_limit_rad[1]));
  CHECK(m.mass_kg[1] == Approx(1.7));  // the tool is folded into body 2
}

TEST_CASE("URDF: folding a fixed link gives the same dynamics as a merged link", "[urdf]") {
  // Two point-like halves on a fixed joint versus one link with the combined inertia.
  const std::string half = inertial(1.0, "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"",
                                    "<origin xyz=\"0 0 0\"/>");
  const std::string split =
      robot(link_xml("base", "") + joint_xml("j1", "revolute", "base", "a", "0 1 0") + link_xml("a", half) +
            joint_xml("f", "fixed", "a", "b", "", "<origin xyz=\"0.2 0 0\"/>") + link_xml("b", half));
  // Combined: mass 2 at x = 0.1; about the com each half is 0.1 m away along x.
  const std::string merged = robot(
      link_xml("base", "") + joint_xml("j1", "revolute", "base", "a", "0 1 0") +
      link_xml("a", inertial(2.0, "ixx=\"0.02\" ixy=\"0\" ixz=\"0\" iyy=\"0.04\" iyz=\"0\" izz=\"0.04\"",
                         "<origin xyz=\"0.1 0 0\"/>")));
  const auto ms = parse_urdf(split, "split.urdf");
  const auto mm = parse_urdf(merged, "merged.urdf");
  flex::model::Data ds(ms), dm(mm);
  flex::model::VectorJ q(1);
  q << 0.7;
  CHECK(flex::model::crba(ms, ds, q)(0, 0) == Approx(flex::model::crba(mm, dm, q)(0, 0)).epsilon(1e-12));
  CHECK(flex::model::gravity(ms, ds, q)[0] == Approx(flex::model::gravity(mm, dm, q)[0]).epsilon(1e-12));
}

TEST_CASE("URDF: the joint axis direction is honoured", "[urdf]") {
  // Rotating about -y by q is rotating about +y by -q.
  const auto body = link_xml("l", inertial(1.0));
  const auto plus = parse_urdf(robot(link_xml("base", "") + joint_xml("j", "revolute", "base", "l", "0 1 0") + body), "p");
  const auto minus = parse_urdf(robot(link_xml("base", "") + joint_xml("j", "revolute", "base", "l", "0 -1 0") + body), "m");
  flex::model::Data dp(plus), dmi(minus);
  flex::model::VectorJ q(1), nq(1);
  q << 0.4;
  nq << -0.4;
  CHECK(flex::model::forward_kinematics(plus, dp, q).isApprox(flex::model::forward_kinematics(minus, dmi, nq), 1e-12));
}

TEST_CASE("URDF: every unsupported or invalid input is a clear error", "[urdf]") {
  CHECK(error_of("<robot").find("r.urdf:1: not well-formed XML") == 0);  // tinyxml2's check, before urdfdom
  CHECK(error_of("<robot name=\"r\"/>\n").find("r.urdf: not a valid URDF") == 0);
  CHECK(error_of(two_joint_robot(), "nope") == "r.urdf: unknown base link 'nope'");
  CHECK(error_of(two_joint_robot(), "", "nope") == "r.urdf: unknown tip link 'nope'");
  CHECK(error_of(two_joint_robot(), "l2", "l1") == "r.urdf: tip link 'l1' is not below base link 'l2'");
  const std::string branching =
      robot(link_xml("base", "") + joint_xml("a", "revolute", "base", "l1") + link_xml("l1", inertial()) +
            joint_xml("b", "revolute", "base", "l2") + link_xml("l2", inertial()));
  CHECK(error_of(branching) == "r.urdf: the tree branches at link 'base' (2 child joints); choose the tip link");
  CHECK(error_of(branching, "", "l2") == "");  // a tip makes the chain unique
  CHECK(error_of(robot(link_xml("base", "") + joint_xml("p", "prismatic", "base", "l") + link_xml("l", inertial()))) ==
        "r.urdf: joint 'p': prismatic joints are not supported (revolute, continuous and fixed only)");
  CHECK(error_of(robot(link_xml("base", "") + joint_xml("f", "floating", "base", "l") + link_xml("l", inertial()))) ==
        "r.urdf: joint 'f': floating joints are not supported (revolute, continuous and fixed only)");
  CHECK(error_of(robot(link_xml("base", "") + joint_xml("j", "revolute", "base", "l") + link_xml("l", ""))) ==
        "r.urdf: link 'l' (moved by joint 'j') has no <inertial> mass");
  CHECK(error_of(robot(link_xml("base", "") + joint_xml("j", "revolute", "base", "l") + link_xml("l", inertial(-1.0))))
            .find("r.urdf: link 'l' <inertial>: mass") == 0);
  CHECK(error_of(robot(link_xml("base", "") + joint_xml("j", "revolute", "base", "l") +
                       link_xml("l", inertial(1.0, "ixx=\"0.01\" ixy=\"0.05\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\""))))
            .find("r.urdf: link 'l' <inertial>: inertia is not positive definite") == 0);
  CHECK(error_of(robot(link_xml("base", "") + joint_xml("j", "revolute", "base", "l") +
                       link_xml("l", inertial(1.0, "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.05\""))))
            .find("r.urdf: link 'l' <inertial>: inertia violates the triangle inequality") == 0);
  CHECK(error_of(robot(link_xml("base", "") + joint_xml("f", "fixed", "base", "l") + link_xml("l", ""))) ==
        "r.urdf: no revolute or continuous joint between 'base' and 'l'");
  // Before the first joint nothing moves: a massless base is fine, a bad inertia there too.
  CHECK(error_of(robot(link_xml("base", inertial(-3.0)) + joint_xml("j", "revolute", "base", "l") + link_xml("l", inertial()))) == "");
}

TEST_CASE("URDF: more joints than kMaxJoints are refused", "[urdf]") {
  std::string body = link_xml("l0", "");
  for (int i = 1; i <= flex::model::kMaxJoints + 1; ++i) {
    body += joint_xml("j" + std::to_string(i), "revolute", "l" + std::to_string(i - 1), "l" + std::to_string(i)) +
            link_xml("l" + std::to_string(i), inertial());
  }
  CHECK(error_of(robot(body)).find("more than 12 joints") != std::string::npos);
}

TEST_CASE("URDF: text TinyXML could over-read never reaches urdfdom, the error names the line (fuzz finding)", "[urdf]") {
  // fuzz/regressions/urdf/tinyxml-overread.urdf drove TinyXML 2.6.2 past the end of its buffer.
  // Its first byte above 0x7F (all ASCII before it) is a lead byte that the next byte does not
  // continue: the error's line and column.
  namespace fs = std::filesystem;
  const fs::path source = fs::path(flex::io::default_robot_config_path()).parent_path().parent_path().parent_path().parent_path();
  const std::string path = (source / "fuzz" / "regressions" / "urdf" / "tinyxml-overread.urdf").string();
  std::ifstream in(path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(!text.empty());
  std::size_t first_non_ascii = 0;
  while (first_non_ascii < text.size() && static_cast<unsigned char>(text[first_non_ascii]) < 0x80) ++first_non_ascii;
  REQUIRE(first_non_ascii < text.size());
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(first_non_ascii), '\n');
  const std::size_t column = first_non_ascii - text.rfind('\n', first_non_ascii);  // 1-based: the newline is column 0
  char lead[8];
  std::snprintf(lead, sizeof lead, "0x%02X", static_cast<unsigned>(static_cast<unsigned char>(text[first_non_ascii])));
  std::string message;
  try {
    flex::model::load_urdf(path);
  } catch (const flex::io::InputError& e) {
    message = e.what();
  }
  INFO(message);
  CHECK(message == path + ":" + std::to_string(line) + ": column " + std::to_string(column) + ": byte " + lead +
                       " starts a truncated UTF-8 sequence");

  // Each way a byte sequence can be malformed, at a known line and column.
  const std::string head = "<robot name=\"r\">\n<!-- ";
  CHECK(error_of(head + "\xE2\x82") == "r.urdf:2: column 6: byte 0xE2 starts a UTF-8 sequence that the text ends inside");
  CHECK(error_of(head + "\xE2\x82 -->\n</robot>\n") == "r.urdf:2: column 6: byte 0xE2 starts a truncated UTF-8 sequence");
  CHECK(error_of(head + "\xC0\xAF -->") == "r.urdf:2: column 6: byte 0xC0 is not well-formed UTF-8 (not a lead byte)");
  CHECK(error_of(head + "\xE0\x80\xAF -->") == "r.urdf:2: column 6: byte 0xE0 starts an overlong, surrogate or out-of-range UTF-8 sequence");
  CHECK(error_of(head + "\xED\xA0\x80 -->") == "r.urdf:2: column 6: byte 0xED starts an overlong, surrogate or out-of-range UTF-8 sequence");
  CHECK(error_of(head + "\xF4\x90\x80\x80 -->") == "r.urdf:2: column 6: byte 0xF4 starts an overlong, surrogate or out-of-range UTF-8 sequence");
  CHECK(error_of(head + std::string(1, '\0') + " -->") == "r.urdf:2: column 6: character U+0000 is not allowed in XML");
  CHECK(error_of(head + "\x1B -->") == "r.urdf:2: column 6: character U+001B is not allowed in XML");
  // Well-formed UTF-8 passes on: a comment with non-ASCII characters (2, 3 and 4 bytes).
  const std::string robot_text = two_joint_robot();
  CHECK(error_of(robot_text.substr(0, robot_text.size() - 9) + "<!-- \xC3\xA9 \xE2\x82\xAC \xF0\x9F\x94\xA7 -->\n</robot>\n") == "");
  // Well-formed XML to tinyxml2 or refused with its line: unclosed elements, nesting past 100.
  CHECK(error_of("<robot name=\"r\">\n<link name=\"a\">\n</robot>\n").rfind("r.urdf:", 0) == 0);
  CHECK(error_of("<robot name=\"r\">\n<link name=\"a\">\n</robot>\n").find("not well-formed XML") != std::string::npos);
  std::string deep = "<robot name=\"r\">\n";
  for (int i = 0; i < 200; ++i) deep += "<a>";
  for (int i = 0; i < 200; ++i) deep += "</a>";
  CHECK(error_of(deep + "\n</robot>\n").find("r.urdf:2: not well-formed XML") == 0);
}
