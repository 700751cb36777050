add_library(flex_firmware STATIC src/board_limits.cpp src/tau_dot_estimator.cpp src/torque_loop.cpp src/motor_residual.cpp src/supervisor.cpp src/scope_recorder.cpp src/param_stager.cpp src/tx_queue.cpp
            src/joint_control.cpp src/joint_background.cpp src/joint_app.cpp src/board_io.cpp)
target_include_directories(flex_firmware PUBLIC include)
target_link_libraries(flex_firmware PUBLIC flex_common flex_hal)  # flex_hal: the contract only (flash.hpp)
flex_embedded(flex_firmware)
# The control interrupt's path for speed, the rest of the image for size (-Os): the interrupt's
# budget is per tick (firmware/README.md). FLEX_FAST, FLEX_FASTEST: the top CMakeLists.txt.
set_source_files_properties(src/torque_loop.cpp src/tau_dot_estimator.cpp src/supervisor.cpp src/scope_recorder.cpp
                            PROPERTIES COMPILE_OPTIONS "${FLEX_FAST}")
set_source_files_properties(src/joint_control.cpp PROPERTIES COMPILE_OPTIONS "${FLEX_FASTEST}")
# The receive interrupt's copy into the ring (JointApp::receive): the frame copied inline, not through memcpy.
set_source_files_properties(src/joint_app.cpp src/joint_background.cpp src/tx_queue.cpp PROPERTIES COMPILE_OPTIONS "${FLEX_FAST}")
