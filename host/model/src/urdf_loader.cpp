#include "flex/model/urdf_loader.hpp"

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>

#include "flex/io/input_error.hpp"

namespace flex::model {

namespace {

using io::InputError;

// urdfdom reports parse errors through console_bridge; collect them for the error message.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) messages += (messages.empty() ? "" : "; ") + text;
  }
  std::string messages;
};

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() << pose.position.x, pose.position.y, pose.position.z;
  double x = 0, y = 0, z = 0, w = 1;
  pose.rotation.getQuaternion(x, y, z, w);
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  return t;
}

// A rotation that takes the z axis onto the unit vector `axis`.
Eigen::Matrix3d align_z_to(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
}

// Mass properties about a frame's origin: mass, first moment m c, and inertia about the origin.
struct MassProperties {
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_origin = Eigen::Matrix3d::Zero();

  void add(double m, const Eigen::Vector3d& com, const Eigen::Matrix3d& inertia_com) {
    mass += m;
    first_moment += m * com;
    inertia_origin += inertia_com + m * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
  }
};

void check_inertial(const std::string& file, const urdf::Link& link) {
  const auto& in = *link.inertial;
  const std::string where = "link '" + link.name + "' <inertial>";
  if (!(in.mass > 0.0) || !std::isfinite(in.mass)) {
    throw InputError(file, 0, where + ": mass " + std::to_string(in.mass) + " is not positive");
  }
  Eigen::Matrix3d inertia;
  inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!inertia.allFinite()) throw InputError(file, 0, where + ": inertia is not finite");
  const Eigen::Vector3d e = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia).eigenvalues();
  std::ostringstream values;
  values.precision(6);
  values << e(0) << ", " << e(1) << ", " << e(2);
  if (!(e(0) > 0.0)) {
    throw InputError(file, 0, where + ": inertia is not positive definite (principal moments " + values.str() + ")");
  }
  // Principal moments of a real body: each at most the sum of the other two (tolerance: rounding).
  const double tolerance = 1e-9 * e.sum();
  if (e(2) > e(0) + e(1) + tolerance) {
    throw InputError(file, 0, where + ": inertia violates the triangle inequality (principal moments " +
                                  values.str() + ")");
  }
}

// The text's first character that XML 1.0 does not allow, as (line, column, what), or nullopt:
// every byte sequence must be well-formed UTF-8 (no overlong form, no surrogate, at most
// U+10FFFF) and every character an XML Char (#x9, #xA, #xD, #x20-#xD7FF, #xE000-#xFFFD,
// #x10000-#x10FFFF; so no NUL and no other control character).
struct BadCharacter {
  int line = 1, column = 1;
  std::string what;
};

std::optional<BadCharacter> first_bad_character(const std::string& text) {
  BadCharacter at;
  std::size_t i = 0;
  while (i < text.size()) {
    const auto byte = [&](std::size_t k) { return static_cast<std::uint8_t>(text[k]); };
    const std::uint8_t lead = byte(i);
    // Length and smallest code point of the sequence, from its lead byte (RFC 3629 table).
    int length = 0;
    std::uint32_t cp = 0, least = 0;
    if (lead < 0x80) {
      length = 1, cp = lead;
    } else if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2, cp = lead & 0x1Fu, least = 0x80;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3, cp = lead & 0x0Fu, least = 0x800;
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4, cp = lead & 0x07u, least = 0x10000;
    }
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", lead);
    if (length == 0) {
      at.what = std::string("byte ") + hex + " is not well-formed UTF-8 (not a lead byte)";
      return at;
    }
    if (i + static_cast<std::size_t>(length) > text.size()) {
      at.what = std::string("byte ") + hex + " starts a UTF-8 sequence that the text ends inside";
      return at;
    }
    for (int k = 1; k < length; ++k) {
      const std::uint8_t next = byte(i + static_cast<std::size_t>(k));
      if ((next & 0xC0u) != 0x80u) {
        at.what = std::string("byte ") + hex + " starts a truncated UTF-8 sequence";
        return at;
      }
      cp = (cp << 6) | (next & 0x3Fu);
    }
    if (cp < least || (cp >= 0xD800 && cp <= 0xDFFF) || cp > 0x10FFFF) {
      at.what = std::string("byte ") + hex + " starts an overlong, surrogate or out-of-range UTF-8 sequence";
      return at;
    }
    const bool xml_char = cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0xD7FF) ||
                          (cp >= 0xE000 && cp <= 0xFFFD) || cp >= 0x10000;
    if (!xml_char) {
      char code[16];
      std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(cp));
      at.what = std::string("character ") + code + " is not allowed in XML";
      return at;
    }
    if (cp == '\n') {
      ++at.line;
      at.column = 1;
    } else {
      ++at.column;
    }
    i += static_cast<std::size_t>(length);
  }
  return std::nullopt;
}

// urdfdom 3.0 parses with TinyXML 2.6.2, unmaintained, which over-reads malformed input: it steps
// over a UTF-8 character by its lead byte's length without looking for the terminator
// (TiXmlBase::GetChar, TiXmlParsingData::Stamp), so a sequence the text ends inside carries it
// past the end of the buffer (fuzz_urdf: a heap-buffer-overflow read in TiXmlBase::ReadName), and
// it recurses once per nested element. So the text reaches urdfdom only when it is well-formed
// UTF-8 of XML characters and well-formed XML to tinyxml2 (maintained, bounded by the length,
// nesting limited to 100): then every multi-byte sequence is complete and the nesting shallow.
void check_well_formed(const std::string& xml, const std::string& name) {
  if (const auto bad = first_bad_character(xml)) {
    throw InputError(name, bad->line, "column " + std::to_string(bad->column) + ": " + bad->what);
  }
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS) {
    // ErrorStr() repeats the name, ID and line ahead of the detail ("Line number=N: detail").
    const std::string full = doc.ErrorStr();
    const auto detail = full.find(": ", full.find("Line number="));
    throw InputError(name, doc.ErrorLineNum(), std::string("not well-formed XML: ") + doc.ErrorName() +
                                                   (detail == std::string::npos ? "" : " (" + full.substr(detail + 2) + ")"));
  }
}

// What TinyXML gets: the checked text followed by NUL bytes. Validated text holds no NUL, so
// TinyXML stops at the first; a step of a UTF-8 sequence's length (at most 4 bytes) from any
// byte before it still lands on a NUL inside the buffer: a second line behind the check above.
constexpr std::size_t kTinyXmlPadding = 4;

}  // namespace

Model parse_urdf(const std::string& xml, const std::string& name, const std::string& base_link,
                 const std::string& tip_link) {
  check_well_formed(xml, name);
  std::string padded = xml;
  padded.append(kTinyXmlPadding, '\0');
  CollectingHandler handler;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr urdf;
  try {
    urdf = urdf::parseURDF(padded);
  } catch (const std::exception& e) {
    // urdfdom reports through console_bridge and a null model, but its number parsing may throw.
    console_bridge::useOutputHandler(previous);
    throw InputError(name, 0, std::string("not a valid URDF: ") + e.what());
  }
  console_bridge::useOutputHandler(previous);
  if (!urdf) throw InputError(name, 0, "not a valid URDF: " + (handler.messages.empty() ? "parse failed" : handler.messages));

  const std::string base = base_link.empty() ? urdf->getRoot()->name : base_link;
  const urdf::LinkConstSharedPtr base_ptr = urdf->getLink(base);
  if (!base_ptr) throw InputError(name, 0, "unknown base link '" + base + "'");

  // The chain of joints from the base to the tip.
  std::vector<urdf::JointConstSharedPtr> chain;
  std::string tip = tip_link;
  if (tip.empty()) {
    urdf::LinkConstSharedPtr link = base_ptr;
    while (!link->child_joints.empty()) {
      if (link->child_joints.size() > 1) {
        throw InputError(name, 0, "the tree branches at link '" + link->name + "' (" +
                                      std::to_string(link->child_joints.size()) +
                                      " child joints); choose the tip link");
      }
      chain.push_back(link->child_joints.front());
      link = link->child_links.front();
    }
    tip = link->name;
  } else {
    urdf::LinkConstSharedPtr link = urdf->getLink(tip);
    if (!link) throw InputError(name, 0, "unknown tip link '" + tip + "'");
    while (link->name != base) {
      if (!link->parent_joint) {
        throw InputError(name, 0, "tip link '" + tip + "' is not below base link '" + base + "'");
      }
      chain.insert(chain.begin(), link->parent_joint);
      link = urdf->getLink(link->parent_joint->parent_link_name);
    }
  }

  Model model;
  model.source = name;
  model.base_link = base;
  model.tip_link = tip;
  std::array<MassProperties, kMaxJoints> bodies{};
  // Pose of the current link frame in the current joint frame (or in the base before any joint).
  Eigen::Isometry3d link_in_frame = Eigen::Isometry3d::Identity();
  for (const auto& joint : chain) {
    const std::string where = "joint '" + joint->name + "'";
    const Eigen::Isometry3d origin = link_in_frame * to_isometry(joint->parent_to_joint_origin_transform);
    switch (joint->type) {
      case urdf::Joint::FIXED:
        link_in_frame = origin;
        break;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS: {
        if (model.n == kMaxJoints) {
          throw InputError(name, 0, where + ": more than " + std::to_string(kMaxJoints) + " joints between base and tip");
        }
        const Eigen::Vector3d axis(joint->axis.x, joint->axis.y, joint->axis.z);
        if (!(axis.norm() > 1e-12)) throw InputError(name, 0, where + ": axis is zero");
        const Eigen::Matrix3d align = align_z_to(axis.normalized());
        const int i = model.n++;
        model.parent_rotation[i] = origin.linear() * align;
        model.parent_translation[i] = origin.translation();
        link_in_frame = Eigen::Isometry3d(align.transpose());
        model.joint_names.push_back(joint->name);
        const bool continuous = joint->type == urdf::Joint::CONTINUOUS || !joint->limits;
        const double inf = std::numeric_limits<double>::infinity();
        model.lower_limit_rad.push_back(continuous ? -inf : joint->limits->lower);
        model.upper_limit_rad.push_back(continuous ? inf : joint->limits->upper);
        model.velocity_limit_rad_per_s.push_back(joint->limits ? joint->limits->velocity : 0.0);
        model.effort_limit_Nm.push_back(joint->limits ? joint->limits->effort : 0.0);
        break;
      }
      case urdf::Joint::PRISMATIC:
        throw InputError(name, 0, where + ": prismatic joints are not supported (revolute, continuous and fixed only)");
      case urdf::Joint::FLOATING:
        throw InputError(name, 0, where + ": floating joints are not supported (revolute, continuous and fixed only)");
      case urdf::Joint::PLANAR:
        throw InputError(name, 0, where + ": planar joints are not supported (revolute, continuous and fixed only)");
      default:
        throw InputError(name, 0, where + ": unknown joint type");
    }
    const urdf::LinkConstSharedPtr child = urdf->getLink(joint->child_link_name);
    if (model.n == 0) continue;  // not moving: no dynamics
    const bool moved_by_this_joint = joint->type != urdf::Joint::FIXED;
    if (!child->inertial) {
      if (moved_by_this_joint) {
        throw InputError(name, 0, "link '" + child->name + "' (moved by " + where + ") has no <inertial> mass");
      }
      continue;  // a massless frame folded into the body
    }
    check_inertial(name, *child);
    const Eigen::Isometry3d inertial = link_in_frame * to_isometry(child->inertial->origin);
    Eigen::Matrix3d inertia;
    const auto& in = *child->inertial;
    inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    bodies[model.n - 1].add(in.mass, inertial.translation(),
                            inertial.linear() * inertia * inertial.linear().transpose());
  }
  if (model.n == 0) throw InputError(name, 0, "no revolute or continuous joint between '" + base + "' and '" + tip + "'");
  model.tip_rotation = link_in_frame.linear();
  model.tip_translation = link_in_frame.translation();
  for (int i = 0; i < model.n; ++i) {
    const MassProperties& b = bodies[i];
    const Eigen::Vector3d com = b.first_moment / b.mass;
    model.mass_kg[i] = b.mass;
    model.com_m[i] = com;
    model.inertia_com_kgm2[i] =
        b.inertia_origin - b.mass * (com.squaredNorm() * Eigen::Matrix3d::Identity() - com * com.transpose());
  }
  update_derived_inertia(model);
  return model;
}

Model load_urdf(const std::string& path, const std::string& base_link, const std::string& tip_link) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open for reading");
  std::stringstream text;
  text << in.rdbuf();
  return parse_urdf(text.str(), path, base_link, tip_link);
}

}  // namespace flex::model
