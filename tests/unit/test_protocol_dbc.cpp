// common/protocol/flexjoint.dbc against the C++ layout tables: parsed independently of the code
// that writes it (a small DBC reader below), then IDs, lengths, FD flags, bit positions, sign,
// factors and offsets compared one by one; and the file must be what `flexctl dbc` prints now.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <cstdio>
#include <sstream>

#include "flex/canbus/dbc.hpp"
#include "flex/protocol/messages.hpp"
#include "flex/protocol/value_names.hpp"

using namespace flex::protocol;

namespace {

struct DbcSignal {
  int start = -1, length = 0;
  bool is_signed = false, is_float = false;
  double factor = 0, offset = 0, min = 0, max = 0;
};
struct DbcMessage {
  std::string name;
  int length = 0;
  bool fd = false;
  std::map<std::string, DbcSignal> signals;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A line-by-line reader of the DBC subset the protocol uses (sscanf: std::regex trips GCC 12's
// -Wmaybe-uninitialized at -O1).
std::map<std::uint32_t, DbcMessage> parse_dbc(const std::string& text) {
  std::map<std::uint32_t, DbcMessage> out;
  std::istringstream in(text);
  std::string line;
  std::uint32_t current = 0;
  bool in_message = false;
  while (std::getline(in, line)) {
    unsigned id = 0;
    int length = 0, start = 0, bits = 0;
    char name[64] = {}, sign = 0;
    double factor = 0, offset = 0, lo = 0, hi = 0;
    if (std::sscanf(line.c_str(), "BO_ %u %63[^:]: %d", &id, name, &length) == 3) {
      current = id;
      INFO("duplicate BO_ " << current);
      CHECK(out.count(current) == 0);
      out[current].name = name;
      out[current].length = length;
      in_message = true;
    } else if (std::sscanf(line.c_str(), " SG_ %63s : %d|%d@1%c (%lf,%lf) [%lf|%lf]", name, &start, &bits, &sign, &factor,
                           &offset, &lo, &hi) == 8) {
      REQUIRE(in_message);
      DbcSignal s;
      s.start = start;
      s.length = bits;
      s.is_signed = sign == '-';
      s.factor = factor;
      s.offset = offset;
      s.min = lo;
      s.max = hi;
      out[current].signals[name] = s;
    } else if (std::sscanf(line.c_str(), "BA_ \"VFrameFormat\" BO_ %u %d;", &id, &length) == 2) {
      if (length == 14) out.at(id).fd = true;
    } else if (std::sscanf(line.c_str(), "SIG_VALTYPE_ %u %63s : %d;", &id, name, &length) == 3) {
      if (length == 1) out.at(id).signals.at(name).is_float = true;
    } else if (line.empty()) {
      in_message = false;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("DBC: common/protocol/flexjoint.dbc describes every frame and signal exactly as the tables", "[protocol]") {
  const auto dbc = parse_dbc(read_file(FLEX_SOURCE_DIR "/common/protocol/flexjoint.dbc"));
  std::size_t expected_messages = 0;
  for (const Layout* l : kAllLayouts) {
    for (int i = 1; i <= instances(*l, kMaxJoints); ++i) {
      ++expected_messages;
      const std::uint32_t id = frame_id(*l, i);
      INFO(l->name << " instance " << i << " id " << id);
      REQUIRE(dbc.count(id) == 1);
      const DbcMessage& msg = dbc.at(id);
      CHECK(msg.length == l->length);
      CHECK(msg.fd == l->fd);
      CHECK(msg.signals.size() == static_cast<std::size_t>(l->signal_count) + 1);  // + e2e_crc
      for (int s = 0; s < l->signal_count; ++s) {
        const Signal& sig = l->signals[s];
        INFO("signal " << sig.name);
        REQUIRE(msg.signals.count(sig.name) == 1);
        const DbcSignal& d = msg.signals.at(sig.name);
        CHECK(d.start == sig.start_bit);
        CHECK(d.length == sig.length);
        CHECK(d.is_float == sig.is_float);
        CHECK(d.offset == 0.0);
        if (sig.is_float) continue;
        CHECK(d.is_signed == sig.is_signed);
        CHECK(d.factor == std::ldexp(1.0, -sig.frac_bits));  // exact: powers of two print exactly
        CHECK(d.min == span_min_raw(sig) * d.factor);
        CHECK(d.max == span_max_raw(sig) * d.factor);
      }
      REQUIRE(msg.signals.count("e2e_crc") == 1);
      const DbcSignal& crc = msg.signals.at("e2e_crc");
      CHECK(crc.start == 8 * l->crc_byte);
      CHECK(crc.length == 8 * crc_bytes(l->crc));
      CHECK_FALSE(crc.is_signed);
    }
  }
  CHECK(dbc.size() == expected_messages);  // nothing in the file that the tables do not have
}

// VAL_ ID SIGNAL V "NAME" ... ; -> {(id, signal): {value: name}}.
std::map<std::pair<std::uint32_t, std::string>, std::map<int, std::string>> parse_value_tables(const std::string& text) {
  std::map<std::pair<std::uint32_t, std::string>, std::map<int, std::string>> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VAL_ ", 0) != 0) continue;
    std::istringstream words(line.substr(5));
    std::uint32_t id = 0;
    std::string signal, token;
    words >> id >> signal;
    auto& table = out[{id, signal}];
    INFO(line);
    CHECK(table.empty());  // one VAL_ per signal
    while (words >> token && token != ";") {
      const int value = std::stoi(token);
      std::string name;
      words >> name;
      REQUIRE(name.size() >= 2);
      CHECK(name.front() == '"');
      CHECK(name.back() == '"');
      table[value] = name.substr(1, name.size() - 2);
    }
    CHECK(token == ";");
  }
  return out;
}

TEST_CASE("DBC: VAL_ tables name every enumerated signal's values exactly as flex/protocol/value_names.hpp", "[protocol]") {
  const auto tables = parse_value_tables(read_file(FLEX_SOURCE_DIR "/common/protocol/flexjoint.dbc"));
  std::size_t expected = 0;
  for (const Layout* l : kAllLayouts) {
    for (int i = 1; i <= instances(*l, kMaxJoints); ++i) {
      for (int s = 0; s < l->signal_count; ++s) {
        const ValueTable* names = signal_values(*l, s);
        const auto it = tables.find({frame_id(*l, i), l->signals[s].name});
        INFO(l->name << " instance " << i << " signal " << l->signals[s].name);
        if (names == nullptr) {
          CHECK(it == tables.end());
          continue;
        }
        ++expected;
        REQUIRE(it != tables.end());
        CHECK(it->second.size() == static_cast<std::size_t>(names->count));
        for (int k = 0; k < names->count; ++k) CHECK(it->second.at(names->entries[k].value) == names->entries[k].name);
      }
    }
  }
  CHECK(expected > 0);
  CHECK(tables.size() == expected);
  // The four: state, fault, command, mode.
  CHECK(tables.at({0x103, "state"}).at(3) == "safe_stop");
  CHECK(tables.at({0x123, "fault"}).at(1) == "command_timeout");
  CHECK(tables.at({0x002, "command"}).at(1) == "enable");
  CHECK(tables.at({0x020, "mode"}).at(2) == "damp");
}

TEST_CASE("DBC: the file is what flexctl dbc prints (regenerate: flexctl dbc > common/protocol/flexjoint.dbc)",
          "[protocol]") {
  CHECK(read_file(FLEX_SOURCE_DIR "/common/protocol/flexjoint.dbc") == flex::canbus::protocol_dbc(kMaxJoints));
}
