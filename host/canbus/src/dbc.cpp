#include "flex/canbus/dbc.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "flex/protocol/messages.hpp"

namespace flex::canbus {

namespace {

using protocol::Layout;
using protocol::Signal;

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double factor(const Signal& s) {
  double f = 1.0;
  for (int i = 0; i < s.frac_bits; ++i) f *= 0.5;
  return f;
}

std::string message_name(const Layout& l, int instance) {
  return l.per_joint ? std::string(l.name) + "_" + std::to_string(instance) : std::string(l.name);
}

std::string receivers(const Layout& l, int instance, int joints) {
  if (l.direction == protocol::Direction::kJointToNode) return "Node";
  int first = 1, last = joints;
  if (&l == &protocol::kCommandPartLayout) {  // group g carries joints 3g-2 ... 3g
    first = 3 * instance - 2;
    last = std::min(joints, 3 * instance);
  } else if (l.per_joint) {
    first = last = instance;
  }
  std::string r;
  for (int j = first; j <= last; ++j) r += (j > first ? "," : "") + std::string("Joint") + std::to_string(j);
  return r;
}

std::string sender(const Layout& l, int instance) {
  return l.direction == protocol::Direction::kNodeToJoint ? "Node" : "Joint" + std::to_string(instance);
}

void signal_line(std::ostringstream& out, const char* name, int start, int length, bool is_signed, double f, double lo,
                 double hi, const char* unit, const std::string& rx) {
  out << " SG_ " << name << " : " << start << "|" << length << "@1" << (is_signed ? "-" : "+") << " (" << number(f)
      << ",0) [" << number(lo) << "|" << number(hi) << "] \"" << unit << "\" " << rx << "\n";
}

}  // namespace

std::string protocol_dbc(int joints) {
  std::ostringstream out;
  out << "VERSION \"flexjoint " << int{protocol::kVersionMajor} << "." << int{protocol::kVersionMinor} << "\"\n\n";
  out << "NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\nBS_:\n\nBU_: Node";
  for (int j = 1; j <= joints; ++j) out << " Joint" << j;
  out << "\n\n";
  std::ostringstream attributes, comments, value_types;
  for (const Layout* l : protocol::kAllLayouts) {
    for (int i = 1; i <= protocol::instances(*l, joints); ++i) {
      const std::uint32_t id = protocol::frame_id(*l, i);
      const std::string rx = receivers(*l, i, joints);
      out << "BO_ " << id << " " << message_name(*l, i) << ": " << int{l->length} << " " << sender(*l, i) << "\n";
      for (int s = 0; s < l->signal_count; ++s) {
        const Signal& sig = l->signals[s];
        const double f = factor(sig);
        if (sig.is_float) {
          constexpr double kFloatMax = 3.4028234663852886e38;
          signal_line(out, sig.name, sig.start_bit, sig.length, true, 1.0, -kFloatMax, kFloatMax, sig.unit, rx);
          value_types << "SIG_VALTYPE_ " << id << " " << sig.name << " : 1;\n";
        } else {
          signal_line(out, sig.name, sig.start_bit, sig.length, sig.is_signed, f, sig.min_raw * f, sig.max_raw * f, sig.unit, rx);
        }
      }
      const int crc_bits = 8 * protocol::crc_bytes(l->crc);
      const double crc_max = crc_bits == 32 ? 4294967295.0 : static_cast<double>((1ull << crc_bits) - 1);
      signal_line(out, "e2e_crc", 8 * l->crc_byte, crc_bits, false, 1.0, 0.0, crc_max, "", rx);
      out << "\n";
      if (l->fd) attributes << "BA_ \"VFrameFormat\" BO_ " << id << " 14;\n";
      const char* crc_name = l->crc == protocol::CrcKind::kCrc32P4     ? "CRC-32P4"
                             : l->crc == protocol::CrcKind::kCrc16Ccitt ? "CRC-16/CCITT-FALSE"
                                                                        : "CRC-8/SAE-J1850";
      comments << "CM_ BO_ " << id << " \"" << (l->timing == protocol::Timing::kCyclic     ? "cyclic"
                                                 : l->timing == protocol::Timing::kSporadic ? "sporadic"
                                                                                            : "offline (only while the board is not enabled)")
               << "; e2e_crc: " << crc_name << " over the identifier (2 bytes, little-endian) and every other byte\";\n";
    }
  }
  out << comments.str() << "\n";
  out << "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\",\"reserved\","
         "\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
         "\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n";
  out << "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n";
  out << attributes.str();
  out << value_types.str();
  return out.str();
}

}  // namespace flex::canbus
