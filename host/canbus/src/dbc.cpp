#include "flex/canbus/dbc.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "flex/protocol/crc.hpp"
#include "flex/protocol/messages.hpp"
#include "flex/protocol/value_names.hpp"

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

std::string hex(std::uint32_t v, int digits) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", digits, v);
  return buf;
}

std::string byte_range(int first, int last) {
  return first == last ? "byte " + std::to_string(first) : "bytes " + std::to_string(first) + " to " + std::to_string(last);
}

const char* timing_text(const Layout& l) {
  return l.timing == protocol::Timing::kCyclic     ? "cyclic"
         : l.timing == protocol::Timing::kSporadic ? "sporadic"
                                                    : "offline (only while the board is not enabled)";
}

// The E2E CRC of one message, stated so that a reader can implement it from the DBC alone: the
// Rocksoft parameters, the exact bytes in their order, where the result sits, the counter's part.
std::string crc_comment(const Layout& l, std::uint32_t id) {
  const protocol::CrcParameters p = protocol::crc_parameters(l.crc);
  const int digits = p.width / 4, crc_first = l.crc_byte, crc_last = l.crc_byte + protocol::crc_bytes(l.crc) - 1;
  const Signal& counter = l.signals[l.counter];
  std::string t = "end-to-end CRC " + std::string(p.name) + ": width " + std::to_string(p.width) + " bits, polynomial " +
                  hex(p.poly, digits) + " (normal form, x^" + std::to_string(p.width) + " implied), init " + hex(p.init, digits) +
                  (p.reflected ? ", input bytes reflected, output reflected" : ", input not reflected, output not reflected") +
                  ", xor-out " + hex(p.xor_out, digits) + "; check value " + hex(p.check, digits) +
                  " over the 9 ASCII bytes 123456789. Computed over, in this order: the frame identifier " + hex(id, 3) +
                  " as 2 bytes, low byte first (" + hex(id & 0xFFu, 2) + " " + hex((id >> 8) & 0xFFu, 2) + "); then payload " +
                  byte_range(0, crc_first - 1);
  if (crc_last + 1 < l.length) t += ", then payload " + byte_range(crc_last + 1, l.length - 1);
  t += ". The CRC's own " + byte_range(crc_first, crc_last) + (crc_first == crc_last ? " is" : " are") +
       " left out. The result is stored " +
       (crc_first == crc_last ? std::string("in payload byte ") + std::to_string(crc_first)
                              : "little-endian (low byte first) in payload " + byte_range(crc_first, crc_last)) +
       " (this signal, start bit " + std::to_string(8 * crc_first) + "). The alive counter (signal " + counter.name + ", " +
       std::to_string(counter.length) + " bits at bit " + std::to_string(counter.start_bit) +
       ") and the zero padding are ordinary payload bytes: they enter the CRC where they sit, nothing else is added.";
  return t;
}

std::string counter_comment(const Layout& l) {
  const int bits = l.signals[l.counter].length;
  return "alive counter: " + std::to_string(bits) + " bits, one more (modulo " + std::to_string(1 << bits) +
         ") in each successive frame of this identifier; part of the payload, so covered by e2e_crc";
}

}  // namespace

std::string protocol_dbc(int joints) {
  std::ostringstream out;
  out << "VERSION \"flexjoint " << int{protocol::kVersionMajor} << "." << int{protocol::kVersionMinor} << "\"\n\n";
  out << "NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\nBS_:\n\nBU_: Node";
  for (int j = 1; j <= joints; ++j) out << " Joint" << j;
  out << "\n\n";
  std::ostringstream attributes, comments, value_tables, value_types;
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
          signal_line(out, sig.name, sig.start_bit, sig.length, sig.is_signed, f, protocol::span_min_raw(sig) * f,
                      protocol::span_max_raw(sig) * f, sig.unit, rx);
        }
      }
      const int crc_bits = 8 * protocol::crc_bytes(l->crc);
      const double crc_max = crc_bits == 32 ? 4294967295.0 : static_cast<double>((1ull << crc_bits) - 1);
      signal_line(out, "e2e_crc", 8 * l->crc_byte, crc_bits, false, 1.0, 0.0, crc_max, "", rx);
      out << "\n";
      if (l->fd) attributes << "BA_ \"VFrameFormat\" BO_ " << id << " 14;\n";
      comments << "CM_ BO_ " << id << " \"" << timing_text(*l) << "; end-to-end protected by e2e_crc ("
               << protocol::crc_parameters(l->crc).name << ") and the alive counter (signal "
               << l->signals[l->counter].name << "); see their comments\";\n";
      comments << "CM_ SG_ " << id << " " << l->signals[l->counter].name << " \"" << counter_comment(*l) << "\";\n";
      comments << "CM_ SG_ " << id << " e2e_crc \"" << crc_comment(*l, id) << "\";\n";
      for (int s = 0; s < l->signal_count; ++s) {
        const protocol::ValueTable* names = protocol::signal_values(*l, s);
        if (names == nullptr) continue;
        value_tables << "VAL_ " << id << " " << l->signals[s].name;
        for (int k = names->count - 1; k >= 0; --k) {  // descending, as Vector's tools write them
          value_tables << " " << int{names->entries[k].value} << " \"" << names->entries[k].name << "\"";
        }
        value_tables << " ;\n";
      }
    }
  }
  out << comments.str() << "\n";
  out << "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\",\"reserved\","
         "\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
         "\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n";
  out << "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n";
  out << attributes.str();
  out << value_tables.str();
  out << value_types.str();
  return out.str();
}

}  // namespace flex::canbus
