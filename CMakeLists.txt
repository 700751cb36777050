cmake_minimum_required(VERSION 3.25)
project(flexjoint VERSION 0.2.0 LANGUAGES C CXX)

# One source tree, two kinds of build: the host (library code, simulator, flexctl, tests) and the
# Cortex-M4 cross build (only the firmware-side targets: common/, firmware/, hal/ board code).
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FlexOptions)

if(CMAKE_CROSSCOMPILING)
  set(FLEX_BUILD_HOST_DEFAULT OFF)
else()
  set(FLEX_BUILD_HOST_DEFAULT ON)
endif()
option(FLEX_BUILD_HOST "Build the host side: model, simulator, flexctl, tests" ${FLEX_BUILD_HOST_DEFAULT})
option(FLEX_BUILD_TESTS "Build the tests (host builds)" ON)
option(FLEX_BUILD_BENCH "Build the benchmarks (host builds)" ON)
option(FLEX_FUZZ "Build the libFuzzer targets (the fuzz preset, clang)" OFF)
# The Python module flexjoint (python/; pybind11 from Debian): a shared object that links the
# static libraries, so they are built position-independent.
option(FLEX_PYTHON "Build the Python module flexjoint (host builds; needs pybind11-dev and python3-dev; the host preset turns it on)" OFF)
if(FLEX_BUILD_HOST AND FLEX_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  # Position-independent code may not inline or bind a global function of its own file (it could
  # be interposed at load time); nothing here is meant to be interposed, so the compiler may.
  add_compile_options(-fno-semantic-interposition)
endif()

# The cross build's board (the m4 preset: the MPS2 AN386 under QEMU; the g474 preset: the STM32G474).
set(FLEX_FIRMWARE_BOARD "mps2_an386" CACHE STRING "the board the cross build makes images for: mps2_an386 or stm32g474")
set_property(CACHE FLEX_FIRMWARE_BOARD PROPERTY STRINGS mps2_an386 stm32g474)
# The control path's files are built for speed (-O2, -O3) and the rest for size (-Os). On the
# STM32G474 its flash is the bound, not the tick: at 170 MHz (6.8 times the AN386's clock) a 3 kHz
# tick has 56,667 cycles, so every file is built for size there.
if(CMAKE_CROSSCOMPILING AND FLEX_FIRMWARE_BOARD STREQUAL "stm32g474")
  set(FLEX_FAST "-Os")
  set(FLEX_FASTEST "-Os")
else()
  set(FLEX_FAST "-O2")
  set(FLEX_FASTEST "-O3")
endif()

add_subdirectory(common)
add_subdirectory(firmware)
add_subdirectory(hal)

if(CMAKE_CROSSCOMPILING AND FLEX_BUILD_TESTS AND FLEX_FIRMWARE_BOARD STREQUAL "mps2_an386")
  enable_testing()
  add_subdirectory(tests/target)  # common/ checks on the M4 under QEMU
endif()

if(FLEX_BUILD_HOST)
  add_subdirectory(host)
  add_subdirectory(tools)
  if(FLEX_PYTHON)
    add_subdirectory(python)
  endif()
  # The examples as a user sees them (each also built alone against the installed package).
  foreach(example joint_hold model_at_pose decode_log)
    add_subdirectory(examples/${example})
  endforeach()
  include(FlexInstall)
  if(FLEX_FUZZ AND NOT FLEX_BUILD_TESTS)
    add_subdirectory(fuzz)
  endif()
  if(FLEX_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
    add_subdirectory(fuzz)  # replays of the fuzz corpora and past crashes
    if(FLEX_BUILD_BENCH)
      add_subdirectory(bench)
    endif()
  endif()
endif()
