add_library(flex_common STATIC src/joint_params.cpp src/joint_params_record.cpp src/boot/sha256.cpp src/boot/image_header.cpp src/protocol/layout.cpp src/protocol/codec.cpp
            src/protocol/joint_heartbeat.cpp)
target_include_directories(flex_common PUBLIC include)
flex_embedded(flex_common)
set_source_files_properties(src/protocol/codec.cpp src/protocol/joint_heartbeat.cpp PROPERTIES COMPILE_OPTIONS "${FLEX_FAST}")
# flex/common/version.hpp: the project's version for the boards' identity.
configure_file(version/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/flex/common/version.hpp @ONLY)
target_include_directories(flex_common PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
