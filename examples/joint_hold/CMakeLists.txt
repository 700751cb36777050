# A user's own control law through the robot API. Inside the project's build it links the
# project's target; on its own it finds the installed package (find_package(flexjoint)).
cmake_minimum_required(VERSION 3.16)
project(joint_hold CXX)
if(TARGET flex_api)
  set(flexjoint_api flex_api)
else()
  find_package(flexjoint 0.2 CONFIG REQUIRED)
  set(flexjoint_api flexjoint::api)
endif()
add_executable(joint_hold joint_hold.cpp)
target_compile_features(joint_hold PRIVATE cxx_std_20)
target_link_libraries(joint_hold PRIVATE ${flexjoint_api})
