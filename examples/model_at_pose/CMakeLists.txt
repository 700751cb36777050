# A URDF's M, g and J at a pose through the model library. Inside the project's build it links the
# project's target; on its own it finds the installed package (find_package(flexjoint)).
cmake_minimum_required(VERSION 3.16)
project(model_at_pose CXX)
if(TARGET flex_model)
  set(flexjoint_model flex_model)
else()
  find_package(flexjoint 0.2 CONFIG REQUIRED)
  set(flexjoint_model flexjoint::model)
endif()
add_executable(model_at_pose model_at_pose.cpp)
target_compile_features(model_at_pose PRIVATE cxx_std_20)
target_link_libraries(model_at_pose PRIVATE ${flexjoint_model})
