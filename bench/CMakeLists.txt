# Benchmarks (ctest label `bench`, excluded from the host and asan test presets; run them with
# `ctest --preset bench`). Each executable prints one JSON document on stdout.
include(${PROJECT_SOURCE_DIR}/tests/support/kdl_reference.cmake)

# bench_model: flex::model against Orocos KDL on the default robot.
add_executable(bench_model bench_model.cpp)
target_link_libraries(bench_model PRIVATE flex_model flex_kdl_reference)
target_compile_definitions(bench_model PRIVATE
                           FLEX_BENCH_DEFAULT_URDF="${PROJECT_SOURCE_DIR}/config/robots/lwr7/lwr7.urdf"
                           FLEX_BENCH_DEFAULT_BASE="lwr_base"
                           FLEX_BENCH_DEFAULT_TIP="lwr_tcp")
flex_warnings(bench_model)
add_test(NAME bench_model COMMAND bench_model)
set_tests_properties(bench_model PROPERTIES LABELS bench)




# bench_plant: the plant's cost per step and its real-time factor at the torque-loop rate.
find_package(nlohmann_json 3 REQUIRED)
add_executable(bench_plant bench_plant.cpp)
target_link_libraries(bench_plant PRIVATE flex_robot nlohmann_json::nlohmann_json)
flex_warnings(bench_plant)
add_test(NAME bench_plant COMMAND bench_plant)
set_tests_properties(bench_plant PROPERTIES LABELS bench)

# bench_node_cycle: the node's control cycle against the same cycle on KDL.
add_executable(bench_node_cycle bench_node_cycle.cpp)
target_include_directories(bench_node_cycle PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(bench_node_cycle PRIVATE flex_closedloop flex_kdl_reference nlohmann_json::nlohmann_json)
flex_warnings(bench_node_cycle)
add_test(NAME bench_node_cycle COMMAND bench_node_cycle)
set_tests_properties(bench_node_cycle PROPERTIES LABELS bench)

# bench_node_timing: wake-up lateness and deadline misses of the 1 kHz node on the wall clock,
# with and without SCHED_FIFO (10 s each).
add_executable(bench_node_timing bench_node_timing.cpp)
target_link_libraries(bench_node_timing PRIVATE flex_closedloop flex_node nlohmann_json::nlohmann_json)
flex_warnings(bench_node_timing)
add_test(NAME bench_node_timing COMMAND bench_node_timing 10)
set_tests_properties(bench_node_timing PROPERTIES LABELS bench RUN_SERIAL TRUE)

# bench_codec: the cyclic frames' fast path against the table path, and the simulator's real-time
# factor on free-motion over the simulated bus.
add_executable(bench_codec bench_codec.cpp)
target_link_libraries(bench_codec PRIVATE flex_scenarios flex_common nlohmann_json::nlohmann_json)
flex_warnings(bench_codec)
add_test(NAME bench_codec COMMAND bench_codec)
set_tests_properties(bench_codec PROPERTIES LABELS bench RUN_SERIAL TRUE)

# bench_m4_budget: the joint-board image's flash, RAM, stack and instructions per tick (JSON).
find_program(FLEX_PYTHON3_BENCH NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME bench_m4_budget COMMAND ${FLEX_PYTHON3_BENCH} ${PROJECT_SOURCE_DIR}/tools/firmware/m4_budget.py --image ${FLEX_M4_IMAGE})
set_tests_properties(bench_m4_budget PROPERTIES LABELS bench)

# bench_python_calls: the Python module's call overhead against the same calls from C++ (bench_model).
if(FLEX_PYTHON)
  add_test(NAME bench_python_calls COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_python_calls.py $<TARGET_FILE:bench_model>)
  set_tests_properties(bench_python_calls PROPERTIES LABELS bench RUN_SERIAL TRUE ENVIRONMENT "PYTHONPATH=${FLEX_PYTHON_DIR}")
endif()
