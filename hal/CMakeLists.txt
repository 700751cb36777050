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

# The MPS2 AN386 board (Cortex-M4F; QEMU -M mps2-an386): start-up, semihosting, SysTick, and the
# joint-board image with its .bin and .hex, in the m4 cross build.
if(CMAKE_CROSSCOMPILING)
  add_library(flex_hal_mps2 STATIC mps2_an386/src/startup.cpp mps2_an386/src/semihosting.cpp mps2_an386/src/board.cpp
              mps2_an386/src/fault_record.cpp mps2_an386/src/runtime.cpp mps2_an386/src/replay.cpp
              mps2_an386/src/application_boot.cpp)
  target_include_directories(flex_hal_mps2 PUBLIC mps2_an386/include)
  target_link_libraries(flex_hal_mps2 PUBLIC flex_firmware flex_hal)
  flex_embedded(flex_hal_mps2)
  # The interrupt handlers are the control and receive contexts: for speed, as the firmware's control path.
  set_source_files_properties(mps2_an386/src/runtime.cpp PROPERTIES COMPILE_OPTIONS "-O2")

  # The linker script for a code region (ORIGIN, LENGTH), generated into the build tree.
  function(flex_mps2_linker_script name origin length)
    set(FLEX_CODE_ORIGIN ${origin})
    set(FLEX_CODE_LENGTH ${length})
    configure_file(${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386/mps2_an386.ld.in ${CMAKE_CURRENT_BINARY_DIR}/${name}.ld @ONLY)
  endfunction()
  flex_mps2_linker_script(mps2_an386 0x00000000 4M)            # the standalone images: the whole code memory
  flex_mps2_linker_script(mps2_an386_boot 0x00000000 64K)      # the bootloader (flash_map.hpp)
  flex_mps2_linker_script(mps2_an386_slot0 0x00010100 0xFF00)  # an application in slot 0, after its header's 256 bytes
  flex_mps2_linker_script(mps2_an386_slot1 0x00020100 0xFF00)  # and in slot 1
  set(FLEX_MPS2_LD ${CMAKE_CURRENT_BINARY_DIR}/mps2_an386.ld CACHE INTERNAL "the MPS2 AN386 linker script")
  # The product image (the board's runtime), the test image (the same firmware with the budget
  # and fault-test modes), the bootloader, and the product linked into each slot (what a firmware
  # update carries, signed: flexctl image sign), each with its .bin and .hex.
  function(flex_mps2_image image source script)
    add_executable(${image}.elf ${source})
    target_link_libraries(${image}.elf PRIVATE flex_firmware flex_hal_mps2)
    flex_embedded(${image}.elf)
    # -fstack-usage: per-function stack frames, for the budget's static estimate beside the painted stack.
    target_compile_options(${image}.elf PRIVATE -fstack-usage)
    target_link_options(${image}.elf PRIVATE -T${CMAKE_CURRENT_BINARY_DIR}/${script}.ld -nostartfiles --specs=nano.specs
                        -Wl,--gc-sections -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${image}.map)
    set_target_properties(${image}.elf PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386/mps2_an386.ld.in)
    add_custom_command(TARGET ${image}.elf POST_BUILD
      COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${image}.elf> ${CMAKE_CURRENT_BINARY_DIR}/${image}.bin
      COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${image}.elf> ${CMAKE_CURRENT_BINARY_DIR}/${image}.hex
      COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${image}.elf>
      BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/${image}.bin ${CMAKE_CURRENT_BINARY_DIR}/${image}.hex
      VERBATIM)
  endfunction()
  flex_mps2_image(joint-board-mps2 mps2_an386/src/joint_board_main.cpp mps2_an386)
  flex_mps2_image(joint-board-mps2-test mps2_an386/src/joint_board_test_main.cpp mps2_an386)
  flex_mps2_image(joint-boot-mps2 mps2_an386/src/joint_boot_main.cpp mps2_an386_boot)
  flex_mps2_image(joint-board-mps2-slot0 mps2_an386/src/joint_board_main.cpp mps2_an386_slot0)
  flex_mps2_image(joint-board-mps2-slot1 mps2_an386/src/joint_board_main.cpp mps2_an386_slot1)

  # Boot the test image in QEMU (its default mode: the instruction and stack budget, a JSON line).
  add_custom_target(run-qemu
    COMMAND qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none
            -semihosting-config enable=on,target=native -icount shift=5 -kernel $<TARGET_FILE:joint-board-mps2-test.elf>
    DEPENDS joint-board-mps2-test.elf USES_TERMINAL VERBATIM)
  # Load the image onto a real board through OpenOCD (CMSIS-DAP over SWD; see mps2_an386/openocd.cfg).
  add_custom_target(flash
    COMMAND openocd -f ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386/openocd.cfg
            -c "flex_load $<TARGET_FILE:joint-board-mps2.elf>"
    DEPENDS joint-board-mps2.elf USES_TERMINAL VERBATIM)
endif()
