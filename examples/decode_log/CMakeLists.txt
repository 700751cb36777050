# A candump log's decoded signals through the trace library. Inside the project's build it links
# the project's target; on its own it finds the installed package (find_package(flexjoint)).
cmake_minimum_required(VERSION 3.16)
project(decode_log CXX)
if(TARGET flex_trace)
  set(flexjoint_trace flex_trace)
else()
  find_package(flexjoint 0.2 CONFIG REQUIRED)
  set(flexjoint_trace flexjoint::trace)
endif()
add_executable(decode_log decode_log.cpp)
target_compile_features(decode_log PRIVATE cxx_std_20)
target_link_libraries(decode_log PRIVATE ${flexjoint_trace})
