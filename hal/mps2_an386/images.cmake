# The MPS2 AN386 board (Cortex-M4F; QEMU -M mps2-an386): start-up, semihosting, SysTick, the
# runtime's interrupts, and its images (the m4 preset), included by hal/CMakeLists.txt.
add_library(flex_hal_mps2 STATIC mps2_an386/src/startup.cpp mps2_an386/src/semihosting.cpp mps2_an386/src/board.cpp
            mps2_an386/src/fault_record.cpp mps2_an386/src/runtime.cpp mps2_an386/src/replay.cpp
            mps2_an386/src/application_boot.cpp armv7m/hard_fault_entry.cpp)
target_include_directories(flex_hal_mps2 PUBLIC mps2_an386/include)
target_link_libraries(flex_hal_mps2 PUBLIC flex_firmware flex_hal)
flex_embedded(flex_hal_mps2)
# The interrupt handlers are the control and receive contexts: for speed, as the firmware's control path.
set_source_files_properties(mps2_an386/src/runtime.cpp PROPERTIES COMPILE_OPTIONS "-O2")

set(ram 0x20000000 4M)  # ZBT SSRAM2/3
flex_linker_script(mps2_an386 0x00000000 4M ${ram})            # the standalone images: the whole code memory
flex_linker_script(mps2_an386_boot 0x00000000 64K ${ram})      # the bootloader (flash_map.hpp)
flex_linker_script(mps2_an386_slot0 0x00010100 0xFF00 ${ram})  # an application in slot 0, after its header's 256 bytes
flex_linker_script(mps2_an386_slot1 0x00020100 0xFF00 ${ram})  # and in slot 1
set(FLEX_MPS2_LD ${CMAKE_CURRENT_BINARY_DIR}/mps2_an386.ld CACHE INTERNAL "the MPS2 AN386 linker script")
# The product image (the board's runtime), the test image (the same firmware with the budget
# and fault-test modes), the bootloader, and the product linked into each slot (what a firmware
# update carries, signed: flexctl image sign).
flex_firmware_image(joint-board-mps2 mps2_an386/src/joint_board_main.cpp mps2_an386 flex_hal_mps2)
flex_firmware_image(joint-board-mps2-test mps2_an386/src/joint_board_test_main.cpp mps2_an386 flex_hal_mps2)
flex_firmware_image(joint-boot-mps2 mps2_an386/src/joint_boot_main.cpp mps2_an386_boot flex_hal_mps2)
flex_firmware_image(joint-board-mps2-slot0 mps2_an386/src/joint_board_main.cpp mps2_an386_slot0 flex_hal_mps2)
flex_firmware_image(joint-board-mps2-slot1 mps2_an386/src/joint_board_main.cpp mps2_an386_slot1 flex_hal_mps2)
foreach(slot 0 1)  # a slot's image is started by the bootloader: its mode alone (joint_board_main.cpp)
  target_compile_definitions(joint-board-mps2-slot${slot}.elf PRIVATE FLEX_MPS2_SLOT_IMAGE=1)
endforeach()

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
