// flexctl board-config: each joint board's configuration as the node writes it (robot::board_config),
// as lines for a reader or as the C++ header a board image takes its defaults from.
#include <iostream>

#include "command.hpp"
#include "flex/robot/board_config_source.hpp"

namespace flex::cli {

void add_board_config_command(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("board-config", "Each joint board's configuration from ROBOT.yaml: the parameter set the node writes, the periods and counters");
  struct Options {
    std::string config, format = "text";
    std::vector<std::string> sets;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--config", o->config, "ROBOT.yaml (default: the project's lwr7)");
  add_set_option(cmd, o->sets);
  cmd->add_option("--format", o->format, "text (one line a joint) or cpp (a header for a board image's defaults)")
      ->check(CLI::IsMember({"text", "cpp"}));
  cmd->callback([o, &action] {
    action = [o] {
      const robot::Robot robot = robot::load_robot(o->config, o->sets);
      if (o->format == "cpp") {
        std::cout << robot::board_config_header(robot, o->config.empty() ? "config/robots/lwr7/robot.yaml" : o->config);
      } else {
        std::cout << robot::board_config_text(robot);
      }
      return 0;
    };
  });
}

}  // namespace flex::cli
