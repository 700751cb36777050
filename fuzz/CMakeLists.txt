# Fuzz targets (libFuzzer, clang). The `fuzz` preset builds them instrumented (FLEX_FUZZ) for
# `tools/run fuzz`; the host build compiles the same targets with a standalone main that replays
# their corpus and every past crash (fuzz/regressions/<target>/) as a unit test.
set(FLEX_FUZZ_TARGETS protocol candump config_yaml urdf updater)
set(FLEX_FUZZ_LIBS_protocol flex_firmware flex_common)
set(FLEX_FUZZ_LIBS_candump flex_trace)
set(FLEX_FUZZ_LIBS_config_yaml flex_io)
set(FLEX_FUZZ_LIBS_urdf flex_model flex_io)
set(FLEX_FUZZ_LIBS_updater flex_firmware flex_common flex_hal_sim)

if(FLEX_FUZZ)
  add_custom_target(fuzz_targets)
endif()
foreach(t IN LISTS FLEX_FUZZ_TARGETS)
  if(FLEX_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE ${FLEX_FUZZ_LIBS_${t}})
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_targets fuzz_${t})
  else()
    add_executable(fuzz_${t}_replay fuzz_${t}.cpp standalone_main.cpp)
    target_link_libraries(fuzz_${t}_replay PRIVATE ${FLEX_FUZZ_LIBS_${t}})
    flex_warnings(fuzz_${t}_replay)
    add_test(NAME "unit: fuzz ${t}: corpus and past crashes"
             COMMAND fuzz_${t}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${t})
    # Under the asan preset: the leaks of third-party libraries (urdfdom) are suppressed, ours not.
    set_tests_properties("unit: fuzz ${t}: corpus and past crashes" PROPERTIES LABELS unit
                         ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  endif()
endforeach()
