find_package(Catch2 2 REQUIRED)
include(Catch)

# Catch2's main, compiled once for every test executable.
add_library(flex_test_main OBJECT support/catch_main.cpp)
target_link_libraries(flex_test_main PUBLIC Catch2::Catch2)
# Catch2's runner alone (no code under test): unoptimized, it compiles in a third of the time
# (the largest single file of the sanitizer build), and the tests' run time is theirs, not its.
target_compile_options(flex_test_main PRIVATE -O0)

# flex_test(NAME LABEL SOURCES... [LIBS ...]): a Catch2 executable whose test cases become ctest
# tests with the given label. `-w NoTests`: a ctest entry whose name matches no test case fails
# (exit 2) instead of passing with "No test cases matched". Every executable is listed for the
# registration check below (one ctest entry per test case, no ';' in a name).
function(flex_test name label)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_link_libraries(${name} PRIVATE flex_test_main Catch2::Catch2 ${ARG_LIBS})
  flex_warnings(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}: " EXTRA_ARGS -w NoTests PROPERTIES LABELS ${label})
  set_property(GLOBAL APPEND PROPERTY FLEX_CATCH_TESTS "${name}=$<TARGET_FILE:${name}>")
endfunction()

flex_test(test_common unit SOURCES unit/test_fixed.cpp unit/test_det_math.cpp unit/test_joint_params.cpp unit/test_protocol.cpp
          unit/test_protocol_names.cpp
          LIBS flex_common)
flex_test(test_firmware_torque_loop unit SOURCES unit/test_tau_dot_estimator.cpp unit/test_torque_loop.cpp unit/test_joint_app.cpp
          unit/test_joint_app_safety.cpp unit/test_board_channels.cpp
          LIBS flex_firmware)
flex_test(test_e2e unit SOURCES unit/test_e2e.cpp LIBS flex_firmware)
flex_test(test_config_store unit SOURCES unit/test_config_store.cpp LIBS flex_firmware flex_hal_sim)
flex_test(test_board_info unit SOURCES unit/test_board_info.cpp LIBS flex_firmware flex_hal_sim)
flex_test(test_updater unit SOURCES unit/test_updater.cpp LIBS flex_firmware flex_hal_sim)
flex_test(test_g474 unit SOURCES unit/test_g474_bit_timing.cpp unit/test_g474_flash.cpp unit/test_g474_fdcan.cpp unit/test_g474_clock.cpp unit/test_g474_timers.cpp unit/test_g474_runtime.cpp
          unit/test_g474_clock_start.cpp unit/test_g474_board_io.cpp LIBS flex_hal_stm32g474 flex_firmware)
target_compile_definitions(test_g474 PRIVATE "FLEX_NUCLEO_BOARD_FILE=\"${PROJECT_SOURCE_DIR}/hal/stm32g474/board/nucleo_g474re.hpp\"")
flex_test(test_image_auth unit SOURCES unit/test_image_auth.cpp LIBS flex_common)
flex_test(test_io unit SOURCES unit/test_io.cpp unit/test_robot_config.cpp unit/test_config_overrides.cpp LIBS flex_io flex_offline)
flex_test(test_model unit SOURCES unit/test_urdf_loader.cpp unit/test_fast_sincos.cpp LIBS flex_model)
flex_test(test_design unit SOURCES unit/test_design.cpp LIBS flex_robot)
flex_test(test_robot_checks unit SOURCES unit/test_robot_checks.cpp LIBS flex_robot)
flex_test(test_stiffness_transition unit SOURCES unit/test_stiffness_transition.cpp LIBS flex_control)
flex_test(test_no_allocation unit SOURCES unit/test_no_allocation.cpp LIBS flex_robot flex_node flex_api)

# The command line, run as a user would run it.
find_program(FLEX_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
# The board's SHA-256 and HMAC against OpenSSL (Python's hashlib and hmac).
add_executable(sha_tool unit/sha_tool.cpp)
target_link_libraries(sha_tool PRIVATE flex_common)
flex_warnings(sha_tool)
add_test(NAME "unit: SHA-256 and HMAC-SHA256 equal to OpenSSL on random inputs"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/unit/sha_openssl.py $<TARGET_FILE:sha_tool>)
set_tests_properties("unit: SHA-256 and HMAC-SHA256 equal to OpenSSL on random inputs" PROPERTIES LABELS unit)
add_test(NAME "cli: flexctl flash --simulate: 7 boards within 2 s, bad images refused by name"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_flash_cli.py $<TARGET_FILE:flexctl>)
set_tests_properties("cli: flexctl flash --simulate: 7 boards within 2 s, bad images refused by name" PROPERTIES LABELS sim)
add_test(NAME "cli: flexctl image keygen, key-page, sign and check: the tag OpenSSL's, every bad image refused by name"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_image_cli.py $<TARGET_FILE:flexctl>)
set_tests_properties("cli: flexctl image keygen, key-page, sign and check: the tag OpenSSL's, every bad image refused by name" PROPERTIES LABELS unit)
add_test(NAME "cli: flexctl torque-loop"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_torque_loop_cli.py
                 $<TARGET_FILE:flexctl> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: flexctl torque-loop" PROPERTIES LABELS unit)

# common/ and firmware/ stay freestanding: no OS, heap or exception headers.
add_test(NAME "purity: common and firmware includes"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/purity/check_includes.py ${PROJECT_SOURCE_DIR})
set_tests_properties("purity: common and firmware includes" PROPERTIES LABELS unit)
flex_test(test_sim sim SOURCES sim/test_plant.cpp LIBS flex_robot)
add_subdirectory(model)
flex_test(test_scenarios sim SOURCES sim/test_scenarios.cpp LIBS flex_scenarios)
target_compile_definitions(test_scenarios PRIVATE FLEX_TEST_IIWA14_CONFIG="${PROJECT_SOURCE_DIR}/tests/data/iiwa14_robot.yaml")
flex_test(test_mode_fit unit SOURCES sim/test_mode_fit.cpp LIBS flex_scenarios)
flex_test(test_closed_loop sim SOURCES sim/test_params_update.cpp sim/test_ideal_bus.cpp sim/test_fault_plan.cpp LIBS flex_closedloop)
target_compile_definitions(test_closed_loop PRIVATE FLEX_TEST_IIWA14_CONFIG="${PROJECT_SOURCE_DIR}/tests/data/iiwa14_robot.yaml")
flex_test(test_protocol_dbc unit SOURCES unit/test_protocol_dbc.cpp LIBS flex_canbus)
target_compile_definitions(test_protocol_dbc PRIVATE FLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME "cli: flexctl bus-budget and dbc"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bus_budget_cli.py $<TARGET_FILE:flexctl> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: flexctl bus-budget and dbc" PROPERTIES LABELS unit)
flex_test(test_sim_bus unit SOURCES unit/test_sim_bus.cpp LIBS flex_hal_sim)
# The E2E CRC implemented from the DBC's comments alone, on frames of every identifier and on a
# simulator log.
add_executable(every_frame_log trace/every_frame_log.cpp)
target_link_libraries(every_frame_log PRIVATE flex_trace flex_common)
flex_warnings(every_frame_log)
add_test(NAME "cli: the DBC's E2E CRC comments implemented alone check every frame the project encodes"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_dbc_crc_cli.py $<TARGET_FILE:flexctl>
                 $<TARGET_FILE:every_frame_log> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: the DBC's E2E CRC comments implemented alone check every frame the project encodes" PROPERTIES LABELS unit)
add_test(NAME "cli: parameter safety of --set on design, sim, node, virtual-robot"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_param_safety_cli.py $<TARGET_FILE:flexctl>)
set_tests_properties("cli: parameter safety of --set on design, sim, node, virtual-robot" PROPERTIES LABELS unit)
add_test(NAME "cli: flexctl sim over CAN" COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_sim_can_cli.py $<TARGET_FILE:flexctl>)
set_tests_properties("cli: flexctl sim over CAN" PROPERTIES LABELS sim)

# The node's protocol side against the virtual robot in process (lockstep).
flex_test(test_node sim SOURCES node/test_node_lockstep.cpp LIBS flex_closedloop flex_node)
# The robot API in one executable (one link of the host libraries per build: CI time).
flex_test(test_robot_api sim SOURCES node/test_robot_api.cpp node/test_simulated_session.cpp node/test_impedance_laws.cpp node/test_config_reloader.cpp
          trace/test_law_replay.cpp LIBS flex_api)
flex_test(test_board_client unit SOURCES node/test_board_client.cpp LIBS flex_boards flex_firmware flex_hal_sim)
flex_test(test_board_flasher sim SOURCES node/test_board_flasher.cpp LIBS flex_boards)
flex_test(test_virtual_update sim SOURCES node/test_virtual_update.cpp LIBS flex_boards flex_closedloop)

# The whole robot across a real kernel CAN stack: node and virtual robot on vcan, in User-Mode
# Linux where this kernel has no vcan (tests/socketcan/vcan_robot.sh). Function, not timing.
# Not under the sanitizers: ASan's shadow memory does not fit a small UML guest.
if(NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  add_test(NAME "socketcan: node and virtual-robot over vcan (lockstep, 10 s), trace record, replay and interop"
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/socketcan/vcan_robot.sh $<TARGET_FILE:flexctl>
                   ${CMAKE_CURRENT_BINARY_DIR}/vcan-run 10)
  set_tests_properties("socketcan: node and virtual-robot over vcan (lockstep, 10 s), trace record, replay and interop"
                       PROPERTIES LABELS socketcan RUN_SERIAL TRUE TIMEOUT 600 ENVIRONMENT "FLEX_JOINT_HOLD=$<TARGET_FILE:joint_hold>")
endif()
add_test(NAME "cli: flexctl node and virtual-robot errors" COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_node_cli.py $<TARGET_FILE:flexctl>)
set_tests_properties("cli: flexctl node and virtual-robot errors" PROPERTIES LABELS unit)

# Bit-exactness of the joint-board image (m4 preset) against the host build of the same source:
# a vector recorded from the simulator (enable, watchdog expiry, faults, corrupted frames) runs
# through both; every output byte must agree. Needs the m4 build (tools/run builds it first).
add_executable(joint_vector firmware/joint_vector.cpp)
target_link_libraries(joint_vector PRIVATE flex_closedloop flex_firmware)
flex_warnings(joint_vector)
set(FLEX_M4_IMAGE "${PROJECT_SOURCE_DIR}/build/m4/hal/joint-board-mps2.elf" CACHE FILEPATH
    "the joint-board image of the m4 preset, for the bit-exact test")
add_test(NAME "firmware: joint-board image under QEMU bit-exact with the host build"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/bit_exact.py
                 --joint-vector $<TARGET_FILE:joint_vector> --image ${FLEX_M4_IMAGE}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/bit-exact)
set_tests_properties("firmware: joint-board image under QEMU bit-exact with the host build" PROPERTIES LABELS firmware)
# The image's budgets (flash, static RAM, painted stack, instructions per tick under QEMU -icount)
# and no heap or exception support linked.
get_filename_component(FLEX_M4_IMAGE_DIR ${FLEX_M4_IMAGE} DIRECTORY)
set(FLEX_M4_TEST_IMAGE "${FLEX_M4_IMAGE_DIR}/joint-board-mps2-test.elf" CACHE FILEPATH
    "the joint-board test image of the m4 preset (budgets, fault tests)")
add_test(NAME "firmware: joint-board image within its budgets, no heap or exceptions linked"
         COMMAND ${FLEX_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/firmware/m4_budget.py --image ${FLEX_M4_IMAGE}
                 --test-image ${FLEX_M4_TEST_IMAGE} --check)
set_tests_properties("firmware: joint-board image within its budgets, no heap or exceptions linked" PROPERTIES LABELS firmware)
# The persistent configuration across real resets of the Cortex-M4.
add_test(NAME "firmware: the persistent configuration under QEMU: a save cut by a reset at every step keeps the old record"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/config_qemu.py --image ${FLEX_M4_TEST_IMAGE})
set_tests_properties("firmware: the persistent configuration under QEMU: a save cut by a reset at every step keeps the old record" PROPERTIES LABELS firmware)
# The bootloader's SHA-256 and HMAC-SHA256 on the Cortex-M4: published vectors and OpenSSL.
add_test(NAME "firmware: SHA-256 and HMAC-SHA256 under QEMU: FIPS 180-4, RFC 4231 and OpenSSL"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/sha_qemu.py --image ${FLEX_M4_TEST_IMAGE})
set_tests_properties("firmware: SHA-256 and HMAC-SHA256 under QEMU: FIPS 180-4, RFC 4231 and OpenSSL" PROPERTIES LABELS firmware)
# The board's own safety under QEMU: a stalled background (watchdog NMI), a HardFault, a receive
# ring overflow: outputs safe, a fault record across the reset, the heartbeat reporting it.
add_test(NAME "firmware: watchdog, HardFault and receive-ring overflow under QEMU"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/fault_tests.py --image ${FLEX_M4_TEST_IMAGE})
set_tests_properties("firmware: watchdog, HardFault and receive-ring overflow under QEMU" PROPERTIES LABELS firmware)
# The bootloader image under QEMU: an update over the board's CAN port, the jump into slot 1,
# the refusals, the configuration kept.
add_executable(boot_vector firmware/boot_vector.cpp)
target_link_libraries(boot_vector PRIVATE flex_firmware flex_hal_sim)
flex_warnings(boot_vector)
add_test(NAME "firmware: the bootloader under QEMU takes a signed image over CAN, starts it in its slot, refuses a flipped bit"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/bootloader_qemu.py --boot ${FLEX_M4_IMAGE_DIR}/joint-boot-mps2.elf
                 --app-bin ${FLEX_M4_IMAGE_DIR}/joint-board-mps2-slot1.bin --app-bin0 ${FLEX_M4_IMAGE_DIR}/joint-board-mps2-slot0.bin
                 --flexctl $<TARGET_FILE:flexctl>
                 --boot-vector $<TARGET_FILE:boot_vector>)
set_tests_properties("firmware: the bootloader under QEMU takes a signed image over CAN, starts it in its slot, refuses a flipped bit"
                     PROPERTIES LABELS firmware)
add_subdirectory(target)  # the target checks of common/, on the host
# The flash path for a real board: OpenOCD parses the board configuration (no probe needed).
add_test(NAME "firmware: OpenOCD accepts the MPS2 AN386 board configuration"
         COMMAND openocd -f ${PROJECT_SOURCE_DIR}/hal/mps2_an386/openocd.cfg -c "echo flex-config-parsed; shutdown")
set_tests_properties("firmware: OpenOCD accepts the MPS2 AN386 board configuration" PROPERTIES LABELS firmware
                     PASS_REGULAR_EXPRESSION "flex-config-parsed")
# The STM32G474 images (the g474 preset; tools/run builds it before the tests): OpenOCD parses the
# NUCLEO-G474RE's configuration and runs the build's flash target with the probe's commands stubbed.
set(FLEX_G474_BUILD_DIR "${PROJECT_SOURCE_DIR}/build/g474" CACHE PATH "the g474 preset's build folder, for its image checks")
add_test(NAME "firmware: OpenOCD accepts the NUCLEO-G474RE configuration and the flash-g474 target, without a probe"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/openocd_g474.py --cfg ${PROJECT_SOURCE_DIR}/hal/stm32g474/openocd.cfg
                 --memory-map ${PROJECT_SOURCE_DIR}/hal/stm32g474/include/flex/hal/stm32g474/memory_map.hpp --build ${FLEX_G474_BUILD_DIR})
set_tests_properties("firmware: OpenOCD accepts the NUCLEO-G474RE configuration and the flash-g474 target, without a probe"
                     PROPERTIES LABELS firmware)
# The g474 images against their budgets and RM0440's memory map: flash, static RAM, the stack's
# static worst case over GCC's call graph (bounded), no heap or exceptions, the vector tables, the
# sections inside their regions.
add_test(NAME "firmware: g474 images within their budgets and the memory map, the stack bounded, no heap or exceptions linked"
         COMMAND ${FLEX_PYTHON3} ${PROJECT_SOURCE_DIR}/tools/firmware/g474_image_check.py --dir ${FLEX_G474_BUILD_DIR}/hal --check)
set_tests_properties("firmware: g474 images within their budgets and the memory map, the stack bounded, no heap or exceptions linked"
                     PROPERTIES LABELS firmware)
# The checkers above can fail: a deep frame, recursion, dynamic frames and an unreviewed indirect
# call in programs built here; broken copies of the g474 images (a vector, the initial SP, a slot).
add_test(NAME "firmware: the stack and image checkers catch a deep frame, recursion, a dynamic frame, an unreviewed indirect call and broken vector tables"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/firmware/checkers_selftest.py --g474-build ${FLEX_G474_BUILD_DIR})
set_tests_properties("firmware: the stack and image checkers catch a deep frame, recursion, a dynamic frame, an unreviewed indirect call and broken vector tables"
                     PROPERTIES LABELS firmware)
flex_test(test_trace sim SOURCES trace/test_trace.cpp LIBS flex_trace flex_closedloop flex_node)
flex_test(test_node_inputs unit SOURCES trace/test_node_inputs.cpp LIBS flex_trace flex_closedloop)
flex_test(test_trace_tools unit SOURCES unit/test_bus_replay.cpp trace/test_scope_session.cpp LIBS flex_trace flex_firmware)
flex_test(test_atomic_file unit SOURCES unit/test_atomic_file.cpp LIBS flex_io)
add_test(NAME "cli: flexctl output files: umask modes, --out and --force, output over input, plot paths, log timestamps"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_output_files_cli.py $<TARGET_FILE:flexctl>)
set_tests_properties("cli: flexctl output files: umask modes, --out and --force, output over input, plot paths, log timestamps"
                     PROPERTIES LABELS sim)
# The longest entry, in two shards of the scenarios that run side by side; COST makes `ctest -j`
# start them first, so that the others run beside them rather than after. Under the sanitizers it
# took 336 of the tier's 619 s on 2 cores (half of `tools/run test`'s margin to 30 minutes): there
# a contact run and a fault run go through the same replay code (and test_trace replays a
# simulator trace in process); every scenario replays in the host build.
if(CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  add_test(NAME "cli: the CAN logs flexctl sim writes for impact and node-silent replay bit-exactly into the node and every board (the sanitizer build's share)"
           COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_sim_replay_cli.py $<TARGET_FILE:flexctl> impact node-silent)
  set_tests_properties("cli: the CAN logs flexctl sim writes for impact and node-silent replay bit-exactly into the node and every board (the sanitizer build's share)"
                       PROPERTIES LABELS sim COST 1000)
else()
  foreach(shard 0 1)
    add_test(NAME "cli: every CAN log flexctl sim writes replays bit-exactly into the node and every board (scenarios ${shard} mod 2)"
             COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_sim_replay_cli.py $<TARGET_FILE:flexctl> --shard ${shard}/2)
    set_tests_properties("cli: every CAN log flexctl sim writes replays bit-exactly into the node and every board (scenarios ${shard} mod 2)"
                         PROPERTIES LABELS sim COST 1000)
  endforeach()
endif()

add_test(NAME "cli: config checks: real lines, joints from 1, --set forms, URDF limits, bus load"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_config_checks_cli.py $<TARGET_FILE:flexctl> ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: config checks: real lines, joints from 1, --set forms, URDF limits, bus load" PROPERTIES LABELS unit)

# flexctl's messages (item 7): argument errors as argument errors, --version, model --config;
# design's text; tools/run's steps and what it installs for which job (stand-ins, nothing installed).
add_test(NAME "cli: flexctl argument errors, --version and model --config"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_arguments_cli.py $<TARGET_FILE:flexctl> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_COMMAND})
set_tests_properties("cli: flexctl argument errors, --version and model --config" PROPERTIES LABELS unit)
add_test(NAME "cli: flexctl design text without rounding noise, with the loop's delays"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_design_text_cli.py $<TARGET_FILE:flexctl>)
set_tests_properties("cli: flexctl design text without rounding noise, with the loop's delays" PROPERTIES LABELS unit)
add_test(NAME "cli: tools/run says each step, demo installs only what it needs"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_tools_run.py ${PROJECT_SOURCE_DIR})
set_tests_properties("cli: tools/run says each step, demo installs only what it needs" PROPERTIES LABELS unit)

# Every Catch2 executable: its ctest entries are exactly its test cases (catch_discover_tests
# splits a name at ';' into entries that match nothing), and no name holds a ';'.
get_property(flex_catch_tests GLOBAL PROPERTY FLEX_CATCH_TESTS)
string(REPLACE ";" "\n" flex_catch_tests_text "${flex_catch_tests}")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/catch_tests.txt CONTENT "${flex_catch_tests_text}\n")
add_test(NAME "meta: every ctest entry of a Catch2 executable runs exactly one of its test cases"
         COMMAND ${FLEX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/meta/check_registration.py
                 --list ${CMAKE_CURRENT_BINARY_DIR}/catch_tests.txt --ctest ${CMAKE_CTEST_COMMAND}
                 --build ${PROJECT_BINARY_DIR})
set_tests_properties("meta: every ctest entry of a Catch2 executable runs exactly one of its test cases" PROPERTIES LABELS unit)

# A user's own law through the robot API as a user builds it (examples/joint_hold), on the
# simulated robot; the socketcan tier runs it against flexctl virtual-robot over vcan.
add_test(NAME "sim: examples/joint_hold, a user's own law in about 30 lines, holds the simulated arm" COMMAND joint_hold --duration 2)
set_tests_properties("sim: examples/joint_hold, a user's own law in about 30 lines, holds the simulated arm" PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "\"completed\":true,\"reason\":\"\",\"cycles\":2000,\"strayed_rad\":0\\.0(0|1)")
# The model example on the default robot's URDF: M, g and J at the zero pose as JSON.
add_test(NAME "unit: examples/model_at_pose prints M, g and J of a URDF at a pose"
         COMMAND model_at_pose ${PROJECT_SOURCE_DIR}/config/robots/lwr7/lwr7.urdf 0 0.5 0 -1.2 0 0.8 0)
set_tests_properties("unit: examples/model_at_pose prints M, g and J of a URDF at a pose" PROPERTIES LABELS unit
                     PASS_REGULAR_EXPRESSION "^\\{\"joints\":7,\"M\":\\[\\[[0-9]")
flex_test(test_scenarios_lib unit SOURCES unit/test_design_report.cpp unit/test_scenario_file.cpp unit/test_board_setup.cpp
          LIBS flex_scenarios flex_io)
target_include_directories(test_scenarios_lib PRIVATE ${PROJECT_SOURCE_DIR}/hal/mps2_an386/include)  # the generated defaults
target_compile_definitions(test_scenarios_lib PRIVATE FLEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(test_scenarios_lib PRIVATE FLEX_TEST_IIWA14_CONFIG="${PROJECT_SOURCE_DIR}/tests/data/iiwa14_robot.yaml")

# The installed package as a user gets it: cmake --install into a fresh prefix, examples/joint_hold
# built against it alone (find_package(flexjoint 0.2)) and run, the .deb unpacked and its flexctl run
# on the package's own robot (tests/install/check_install.py). Tier install; not under the
# sanitizers (an instrumented install would need an instrumented user's build).
if(NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  add_test(NAME "install: cmake --install and the .deb give flexctl, the headers and the CMake package; an example builds against them alone"
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/install/check_install.py --build ${PROJECT_BINARY_DIR} --source ${PROJECT_SOURCE_DIR})
  set_tests_properties("install: cmake --install and the .deb give flexctl, the headers and the CMake package; an example builds against them alone"
                       PROPERTIES LABELS install TIMEOUT 600)
endif()

# One torque-loop field added in one place (joint_params.hpp, in a copy of the tree) reaches every
# place a parameter set goes (tests/meta/field_travel.py). Tier meta: it builds a copy (about
# 5 minutes on 2 cores), so it is not among tools/run test's tiers: ctest -L meta.
if(NOT CMAKE_BUILD_TYPE STREQUAL "Sanitize")
  add_test(NAME "meta: a torque-loop field added in one place travels to the record, the CRC, the wire, the board, the texts and the M4 header"
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/meta/field_travel.py --source ${PROJECT_SOURCE_DIR}
                   --work ${PROJECT_BINARY_DIR}/field-travel)
  set_tests_properties("meta: a torque-loop field added in one place travels to the record, the CRC, the wire, the board, the texts and the M4 header"
                       PROPERTIES LABELS meta TIMEOUT 1800)
endif()

# The Python module (python/): pytest under Debian's /usr/bin/python3, one ctest entry per file
# (pytest fails when a file collects no test). The C++ results it must equal come from flexctl of
# this build and, for the stepped closed loop, from step_reference. Tier python.
if(FLEX_PYTHON)
  add_executable(step_reference python/step_reference.cpp)
  target_link_libraries(step_reference PRIVATE flex_api flex_scenarios)
  flex_warnings(step_reference)
  set(FLEX_PYTHON_TEST_ENV "PYTHONPATH=${FLEX_PYTHON_DIR}" "FLEXCTL=$<TARGET_FILE:flexctl>" "STEP_REFERENCE=$<TARGET_FILE:step_reference>"
      "MPLBACKEND=Agg")
  if(FLEX_BUILD_BENCH)
    list(APPEND FLEX_PYTHON_TEST_ENV "BENCH_MODEL=${PROJECT_BINARY_DIR}/bench/bench_model")  # bench/ is added after tests/
  endif()
  foreach(file model design simulation traces errors examples)
    add_test(NAME "python: test_${file}.py"
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${file}.py)
    set_tests_properties("python: test_${file}.py" PROPERTIES LABELS python ENVIRONMENT "${FLEX_PYTHON_TEST_ENV}" TIMEOUT 600)
  endforeach()
endif()
