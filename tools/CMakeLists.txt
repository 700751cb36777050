find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(flexctl flexctl/main.cpp flexctl/torque_loop_command.cpp flexctl/model_command.cpp flexctl/design_command.cpp flexctl/sim_command.cpp
                       flexctl/bus_commands.cpp flexctl/node_commands.cpp flexctl/trace_commands.cpp)
target_link_libraries(flexctl PRIVATE flex_io flex_offline flex_model flex_robot flex_scenarios flex_canbus flex_node flex_hal_socketcan flex_trace CLI11::CLI11 nlohmann_json::nlohmann_json)
flex_warnings(flexctl)
target_compile_definitions(flexctl PRIVATE FLEX_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plots/plot_sim.py")
