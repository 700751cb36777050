find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(flexctl flexctl/main.cpp flexctl/torque_loop_command.cpp flexctl/model_command.cpp flexctl/design_command.cpp flexctl/sim_command.cpp
                       flexctl/bus_commands.cpp flexctl/node_commands.cpp flexctl/trace_commands.cpp flexctl/image_command.cpp
                       flexctl/board_commands.cpp flexctl/board_config_command.cpp)
target_link_libraries(flexctl PRIVATE flex_io flex_offline flex_model flex_robot flex_scenarios flex_canbus flex_node flex_api flex_hal_socketcan flex_trace flex_boards CLI11::CLI11 nlohmann_json::nlohmann_json)
flex_warnings(flexctl)
# CLI11 and nlohmann-json are header-only and in every command's file: parsed once, not eleven
# times (about half of each file's compile time).
target_precompile_headers(flexctl PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp>)
target_compile_definitions(flexctl PRIVATE FLEX_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/tools/plots/plot_sim.py")

# flexctl --version: the project's version and the build's id (cmake/FlexBuildId.cmake), found
# again at every build, so that it names the commit the binary was built from.
set(FLEX_BUILD_ID "" CACHE STRING "the build id flexctl --version prints (default: git describe of the source tree)")
add_custom_target(flex_build_id
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/flex_build_id.hpp
          -DFLEX_BUILD_ID=${FLEX_BUILD_ID} -P ${PROJECT_SOURCE_DIR}/cmake/FlexBuildId.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/flex_build_id.hpp
  COMMENT "flexctl build id"
  VERBATIM)
add_dependencies(flexctl flex_build_id)
target_include_directories(flexctl PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(flexctl PRIVATE FLEX_VERSION="${PROJECT_VERSION}")

# The STM32G474's FDCAN bit timing for kernel clocks, as JSON (hal/stm32g474/README.md's table).
add_executable(g474_bit_timing firmware/g474_bit_timing.cpp)
target_link_libraries(g474_bit_timing PRIVATE flex_hal_stm32g474)
flex_warnings(g474_bit_timing)
