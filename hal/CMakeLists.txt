# The HAL contract (header-only concepts) and its host backends.
add_library(flex_hal INTERFACE)
target_include_directories(flex_hal INTERFACE include)
target_link_libraries(flex_hal INTERFACE flex_common)

if(FLEX_BUILD_HOST)
  add_library(flex_hal_sim STATIC sim/src/sim_bus.cpp)
  target_include_directories(flex_hal_sim PUBLIC sim/include)
  target_link_libraries(flex_hal_sim PUBLIC flex_hal)
  flex_warnings(flex_hal_sim)

  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    add_library(flex_hal_socketcan STATIC socketcan/src/socketcan_port.cpp)
    target_include_directories(flex_hal_socketcan PUBLIC socketcan/include)
    target_link_libraries(flex_hal_socketcan PUBLIC flex_hal)
    flex_warnings(flex_hal_socketcan)
  endif()
endif()
