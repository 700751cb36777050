find_package(yaml-cpp REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
# The URDF's XML is checked with tinyxml2 before urdfdom's TinyXML 2.6.2 sees it (urdf_loader.cpp).
find_package(tinyxml2 REQUIRED)

add_library(flex_io STATIC io/src/input_error.cpp io/src/numbers.cpp io/src/atomic_file.cpp io/src/numeric_csv.cpp
                           io/src/joint_params_yaml.cpp io/src/yaml_fields.cpp io/src/robot_config.cpp
                           io/src/config_overrides.cpp io/src/yaml_source.cpp io/src/joint_numbering.cpp io/src/image_file.cpp
                           io/src/data_dir.cpp)
target_include_directories(flex_io PUBLIC io/include)
target_link_libraries(flex_io PUBLIC flex_common yaml-cpp)
include(GNUInstallDirs)
target_compile_definitions(flex_io PRIVATE
  FLEX_DEFAULT_ROBOT_CONFIG="${PROJECT_SOURCE_DIR}/config/robots/lwr7/robot.yaml"
  FLEX_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/flexjoint")
flex_warnings(flex_io)

add_library(flex_offline STATIC offline/src/torque_loop_csv.cpp)
target_include_directories(flex_offline PUBLIC offline/include)
target_link_libraries(flex_offline PUBLIC flex_common PRIVATE flex_firmware flex_io)
flex_warnings(flex_offline)

add_library(flex_model STATIC model/src/urdf_loader.cpp model/src/data.cpp model/src/algorithms.cpp
                       model/src/equilibrium.cpp)
target_include_directories(flex_model PUBLIC model/include)
target_link_libraries(flex_model PUBLIC Eigen3::Eigen flex_io PRIVATE urdfdom::urdfdom_model console_bridge tinyxml2::tinyxml2)
flex_warnings(flex_model)

add_library(flex_sim STATIC sim/src/plant.cpp sim/src/contacts.cpp sim/src/sensors.cpp)
target_include_directories(flex_sim PUBLIC sim/include)
target_link_libraries(flex_sim PUBLIC flex_model)
flex_warnings(flex_sim)


add_library(flex_design STATIC design/src/stiffness.cpp design/src/damping.cpp design/src/condition18.cpp
                        design/src/jacobi_eigen.cpp)
target_include_directories(flex_design PUBLIC design/include)
target_link_libraries(flex_design PUBLIC flex_model)
flex_warnings(flex_design)

add_library(flex_control STATIC control/src/orientation.cpp control/src/impedance_controller.cpp control/src/stiffness_transition.cpp)
target_include_directories(flex_control PUBLIC control/include)
target_link_libraries(flex_control PUBLIC flex_model flex_design)
flex_warnings(flex_control)

add_library(flex_robot STATIC robot/src/robot.cpp robot/src/controller_setup.cpp robot/src/model_checks.cpp robot/src/bus_load.cpp
                       robot/src/board_setup.cpp robot/src/board_config_source.cpp robot/src/params_update.cpp)
target_include_directories(flex_robot PUBLIC robot/include)
target_link_libraries(flex_robot PUBLIC flex_io flex_model flex_sim flex_control flex_design flex_canbus flex_firmware flex_node)
flex_warnings(flex_robot)

# The central node's protocol side (any transport) and its real-time cycle on Linux.
add_library(flex_node STATIC node/src/node_core.cpp node/src/board_configurator.cpp node/src/realtime.cpp)
target_include_directories(flex_node PUBLIC node/include)
target_link_libraries(flex_node PUBLIC flex_control flex_common)
flex_warnings(flex_node)

# Board management (protocol 1.3): identity, parameters, save, over any bus (BoardLink).
add_library(flex_boards STATIC boards/src/board_client.cpp boards/src/param_text.cpp boards/src/board_flasher.cpp
                        boards/src/sim_update_bus.cpp boards/src/board_update.cpp)
target_include_directories(flex_boards PUBLIC boards/include)
target_link_libraries(flex_boards PUBLIC flex_node flex_common flex_firmware flex_hal_sim PRIVATE flex_io)
flex_warnings(flex_boards)

add_library(flex_closedloop STATIC closedloop/src/closed_loop.cpp closedloop/src/joint_boards.cpp closedloop/src/plant_side.cpp closedloop/src/virtual_board_flash.cpp)
target_include_directories(flex_closedloop PUBLIC closedloop/include)
target_link_libraries(flex_closedloop PUBLIC flex_robot flex_firmware flex_control flex_node flex_hal_sim PRIVATE flex_boards)
flex_warnings(flex_closedloop)

# The robot as a library (api/robot_session.hpp): a control law of one's own, run by the library.
add_library(flex_api STATIC api/src/robot_session.cpp api/src/robot_session_bus.cpp api/src/impedance_laws.cpp api/src/config_reloader.cpp)
target_include_directories(flex_api PUBLIC api/include)
target_link_libraries(flex_api PUBLIC flex_closedloop flex_node flex_robot flex_hal_socketcan flex_trace)
flex_warnings(flex_api)

find_package(nlohmann_json 3 REQUIRED)
add_library(flex_scenarios STATIC scenarios/src/recorder.cpp scenarios/src/design_report.cpp scenarios/src/scenario_file.cpp scenarios/src/scenario_setup.cpp scenarios/src/run.cpp scenarios/src/output_folder.cpp
                                  scenarios/src/registry.cpp scenarios/src/free_motion.cpp
                                  scenarios/src/stiffness_probe.cpp scenarios/src/damping_modes.cpp
                                  scenarios/src/human_interaction.cpp scenarios/src/impact.cpp
                                  scenarios/src/bus_faults.cpp scenarios/src/faults.cpp
                                  scenarios/src/mode_fit.cpp scenarios/src/board_faults.cpp
                                  scenarios/src/stiffness_online.cpp)
target_include_directories(flex_scenarios PUBLIC scenarios/include)
target_link_libraries(flex_scenarios PUBLIC flex_closedloop flex_trace nlohmann_json::nlohmann_json PRIVATE flex_api flex_io)
flex_warnings(flex_scenarios)

# CAN bus tooling on the host: the DBC text, bus timing budgets.
add_library(flex_canbus STATIC canbus/src/dbc.cpp canbus/src/budget.cpp)
target_include_directories(flex_canbus PUBLIC canbus/include)
target_link_libraries(flex_canbus PUBLIC flex_common)
flex_warnings(flex_canbus)

# CAN traces: candump -L logs, decoding by the protocol, replay into the node.
add_library(flex_trace STATIC trace/src/candump_log.cpp trace/src/scope_session.cpp trace/src/decode.cpp trace/src/node_replay.cpp trace/src/joint_replay.cpp
                       trace/src/node_inputs.cpp
                       trace/src/scope.cpp)
target_include_directories(flex_trace PUBLIC trace/include)
target_link_libraries(flex_trace PUBLIC flex_common flex_robot flex_io nlohmann_json::nlohmann_json
                                 PRIVATE flex_node flex_closedloop flex_firmware)
flex_warnings(flex_trace)
