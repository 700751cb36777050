# The STM32G474 (NUCLEO-G474RE) images (the g474 preset), included by hal/CMakeLists.txt: the
# start-up, the bootloader at the start of flash, the application standalone (at 0x08000000, for
# a first bring-up by ST-LINK without the bootloader) and linked for each slot (what an update
# carries, signed: flexctl image sign --hardware stm32g474), each with .bin, .hex and a map.
# Where things lie: include/flex/hal/stm32g474/memory_map.hpp (the static_asserts there and the
# image check, tools/firmware/g474_image_check.py, hold these numbers to it).
set(FLEX_G474_BOARD_FILE "${CMAKE_CURRENT_SOURCE_DIR}/stm32g474/board/nucleo_g474re.hpp" CACHE FILEPATH
    "the board file: the joint's pins and scaling (a copy of stm32g474/board/nucleo_g474re.hpp, edited)")
add_library(flex_hal_g474 STATIC stm32g474/src/startup.cpp armv7m/hard_fault_entry.cpp)
target_link_libraries(flex_hal_g474 PUBLIC flex_firmware flex_hal_stm32g474)
target_compile_definitions(flex_hal_g474 PUBLIC "FLEX_G474_BOARD_FILE=\"${FLEX_G474_BOARD_FILE}\"")
flex_embedded(flex_hal_g474)
target_compile_options(flex_hal_g474 PRIVATE -fstack-usage -fcallgraph-info=su)
# The interrupt contexts as the firmware's control path (FLEX_FAST: for size on this part, the top CMakeLists.txt).
set_source_files_properties(stm32g474/src/application_contexts.cpp PROPERTIES COMPILE_OPTIONS "${FLEX_FAST}")

set(ram 0x20000000 0x17F00)  # SRAM1 + SRAM2 below the handover
flex_linker_script(g474 0x08000000 512K ${ram})        # the standalone application
flex_linker_script(g474_boot 0x08000000 16K ${ram})    # the bootloader
flex_linker_script(g474_slot0 0x08004200 0xFE00 ${ram})  # slot 0 (bank 1), after its header's 512 bytes
flex_linker_script(g474_slot1 0x08040200 0xFE00 ${ram})  # slot 1 (bank 2)
flex_firmware_image(joint-board-g474 "stm32g474/src/joint_board_main.cpp;stm32g474/src/application_contexts.cpp" g474 flex_hal_g474)
flex_firmware_image(joint-boot-g474 stm32g474/src/joint_boot_main.cpp g474_boot flex_hal_g474)
flex_firmware_image(joint-board-g474-slot0 "stm32g474/src/joint_board_main.cpp;stm32g474/src/application_contexts.cpp" g474_slot0 flex_hal_g474)
flex_firmware_image(joint-board-g474-slot1 "stm32g474/src/joint_board_main.cpp;stm32g474/src/application_contexts.cpp" g474_slot1 flex_hal_g474)

# Onto a NUCLEO-G474RE through its ST-LINK (stm32g474/openocd.cfg): with FLEX_G474_SIGNED_IMAGE
# (a signed slot-0 image, flexctl image sign --hardware stm32g474), the bootloader and that image;
# without it, the standalone application for a first bring-up.
set(FLEX_G474_SIGNED_IMAGE "" CACHE FILEPATH "a signed slot-0 image for --target flash-g474 (empty: the standalone application)")
if(FLEX_G474_SIGNED_IMAGE)
  set(flash_command "flex_flash_g474 $<TARGET_FILE:joint-boot-g474.elf> ${FLEX_G474_SIGNED_IMAGE}")
else()
  set(flash_command "flex_flash_app $<TARGET_FILE:joint-board-g474.elf>")
endif()
add_custom_target(flash-g474
  COMMAND openocd -f ${CMAKE_CURRENT_SOURCE_DIR}/stm32g474/openocd.cfg -c "${flash_command}"
  DEPENDS joint-boot-g474.elf joint-board-g474.elf USES_TERMINAL VERBATIM)
