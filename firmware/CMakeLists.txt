add_library(flex_firmware STATIC src/tau_dot_estimator.cpp src/torque_loop.cpp src/motor_residual.cpp src/joint_app.cpp src/board_io.cpp)
target_include_directories(flex_firmware PUBLIC include)
target_link_libraries(flex_firmware PUBLIC flex_common)
flex_embedded(flex_firmware)
