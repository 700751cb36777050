// Built only by tests/meta/field_travel.py, in a copy of the tree whose TorqueLoopParams has one
// field more (travel_check_Nm: a member, an enum value and a kTorqueLoopFields entry, all in
// common/include/flex/common/joint_params.hpp and nowhere else). Checks that the field reaches
// every place a parameter set goes that is not run by the copy's own tests (the board's parameter
// frames and CRC are: test_board_client, test_board_info). Exit 0 when all hold.
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "flex/boards/param_text.hpp"
#include "flex/common/joint_params.hpp"
#include "flex/common/joint_params_record.hpp"
#include "flex/robot/board_config_source.hpp"
#include "flex/robot/board_setup.hpp"

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "travels" : "MISSING", what);
  if (!ok) ++failures;
}

}  // namespace

int main() {
  using namespace flex;
  const TorqueLoopFieldInfo* info = field_info(TorqueLoopField::kTravelCheck);
  check(info != nullptr && std::string(info->key) == "travel_check_Nm" && std::string(key_name(TorqueLoopField::kTravelCheck)) == info->key,
        "the field list: its wire number, key and name");

  TorqueLoopParams p;
  p.travel_check_Nm = std::numeric_limits<double>::quiet_NaN();
  const ParamCheck refused = validate(p);
  check(refused.status == ParamStatus::kNotFinite && refused.field == TorqueLoopField::kTravelCheck,
        "validation: a value that is not finite is refused, blaming the field");

  TorqueLoopParams a;
  a.travel_check_Nm = 0.75;
  std::uint8_t record[kJointParamsRecordBytes];
  write_params_record(a, record);
  TorqueLoopParams back;
  check(read_params_record(record, sizeof record, kJointParamsRecordFormat, back).ok() && back.travel_check_Nm == 0.75,
        "the persistent record: written and read back");
  check(params_record_crc(a) != params_record_crc(TorqueLoopParams{}), "the configuration CRC: covers the field");
  check(as_binary32(a).travel_check_Nm == 0.75 && std::isnan(as_binary32(p).travel_check_Nm), "the wire's binary32 prediction");

  const robot::Robot robot = robot::load_robot();
  const fw::JointAppConfig config = robot::board_config(robot, 0, 1e5);
  check(config.params.travel_check_Nm == TorqueLoopParams{}.travel_check_Nm, "a robot's board set-up (board_params) carries it");
  check(robot::board_config_text(robot).find(" travel_check_Nm=") != std::string::npos, "flexctl board-config's text");
  const std::string header = robot::board_config_header(robot, "robot.yaml");
  check(header.find(", 0.25},\n") != std::string::npos, "the generated header the board image takes its defaults from (the last value)");

  bool keyed = false;
  for (const std::string& k : boards::param_keys()) keyed = keyed || k == "travel_check_Nm";
  const boards::ParamChange change = boards::parse_changes({"travel_check_Nm=0.5"}, TorqueLoopParams{});
  check(keyed && change.after.travel_check_Nm == 0.5 && boards::all_fields(a).size() == static_cast<std::size_t>(kTorqueLoopFieldCount),
        "flexctl params: its key, a change, a whole-set write");
  return failures == 0 ? 0 : 1;
}
