# The HAL contract (header-only concepts) and its host backends.
add_library(flex_hal INTERFACE)
target_include_directories(flex_hal INTERFACE include)
target_link_libraries(flex_hal INTERFACE flex_common)

# The STM32G474 (NUCLEO-G474RE) board support: the parts written from RM0440 that also build for
# the host (against register models in the tests).
add_library(flex_hal_stm32g474 INTERFACE)
target_include_directories(flex_hal_stm32g474 INTERFACE stm32g474/include)
target_link_libraries(flex_hal_stm32g474 INTERFACE flex_hal)

if(FLEX_BUILD_HOST)
  add_library(flex_hal_sim STATIC sim/src/sim_bus.cpp sim/src/sim_flash.cpp sim/src/file_flash.cpp)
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

# The cross build's board (FLEX_FIRMWARE_BOARD, the top CMakeLists.txt): its start-up, linker
# scripts and images.
if(CMAKE_CROSSCOMPILING)
  # The linker script for an image (cortex_m4.ld.in): its code region and RAM, into the build tree.
  function(flex_linker_script name origin length ram_origin ram_length)
    set(FLEX_CODE_ORIGIN ${origin})
    set(FLEX_CODE_LENGTH ${length})
    set(FLEX_RAM_ORIGIN ${ram_origin})
    set(FLEX_RAM_LENGTH ${ram_length})
    configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cortex_m4.ld.in ${CMAKE_CURRENT_BINARY_DIR}/${name}.ld @ONLY)
  endfunction()
  # An image: the ELF from its main source and the board's library, linked by a script, with its
  # map, .bin and .hex; -fstack-usage and -fcallgraph-info (per-function frames and the call
  # graph, for the stack's static worst case: tools/firmware/stack_static.py).
  function(flex_firmware_image image source script board_lib)
    add_executable(${image}.elf ${source})
    target_link_libraries(${image}.elf PRIVATE flex_firmware ${board_lib})
    flex_embedded(${image}.elf)
    target_compile_options(${image}.elf PRIVATE -fstack-usage -fcallgraph-info=su)
    target_link_options(${image}.elf PRIVATE -T${CMAKE_CURRENT_BINARY_DIR}/${script}.ld -nostartfiles --specs=nano.specs
                        -Wl,--gc-sections -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${image}.map)
    set_target_properties(${image}.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cortex_m4.ld.in)
    add_custom_command(TARGET ${image}.elf POST_BUILD
      COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${image}.elf> ${CMAKE_CURRENT_BINARY_DIR}/${image}.bin
      COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${image}.elf> ${CMAKE_CURRENT_BINARY_DIR}/${image}.hex
      COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${image}.elf>
      BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/${image}.bin ${CMAKE_CURRENT_BINARY_DIR}/${image}.hex
      VERBATIM)
  endfunction()
  # The libraries an image links, with their frames and call graph too.
  foreach(lib flex_common flex_firmware)
    target_compile_options(${lib} PRIVATE -fstack-usage -fcallgraph-info=su)
  endforeach()
  if(FLEX_FIRMWARE_BOARD STREQUAL "mps2_an386")
    include(mps2_an386/images.cmake)
  elseif(FLEX_FIRMWARE_BOARD STREQUAL "stm32g474")
    include(stm32g474/images.cmake)
  else()
    message(FATAL_ERROR "FLEX_FIRMWARE_BOARD: '${FLEX_FIRMWARE_BOARD}' is neither mps2_an386 nor stm32g474")
  endif()
endif()
