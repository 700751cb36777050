# The installed package: `cmake --install` puts flexctl, the libraries, their public headers (under
# include/flex/), the default robots (share/flexjoint/robots/), the DBC and the board images (when
# built) into the prefix, with the CMake package flexjoint (flexjoint-config.cmake, its version
# file and the targets flexjoint::<name>, e.g. flexjoint::api for flex_api). CPack makes a Debian
# package of the same content (`cpack -G DEB` in build/host).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Every library a user may link, in dependency order (each one's name without flex_ is its
# exported name).
set(FLEX_PACKAGE_LIBRARIES
    flex_common flex_hal flex_firmware flex_hal_sim flex_hal_socketcan flex_io flex_offline flex_model flex_sim flex_design
    flex_control flex_canbus flex_node flex_robot flex_boards flex_closedloop flex_trace flex_api flex_scenarios)

foreach(lib IN LISTS FLEX_PACKAGE_LIBRARIES)
  if(NOT TARGET ${lib})
    continue()
  endif()
  # Headers from the source tree (and the build tree's generated ones) in the build, from the
  # prefix's include/ once installed.
  get_target_property(dirs ${lib} INTERFACE_INCLUDE_DIRECTORIES)
  set(interface_dirs "")
  foreach(dir IN LISTS dirs)
    list(APPEND interface_dirs "$<BUILD_INTERFACE:${dir}>")
    install(DIRECTORY "${dir}/" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT development FILES_MATCHING PATTERN "*.hpp")
  endforeach()
  list(APPEND interface_dirs "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  set_target_properties(${lib} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${interface_dirs}")
  target_compile_features(${lib} INTERFACE cxx_std_20)  # the headers are C++20 (concepts, <bit>)
  string(REGEX REPLACE "^flex_" "" export_name ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${export_name})
  install(TARGETS ${lib} EXPORT flexjoint-targets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
endforeach()

install(TARGETS flexctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/robots/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flexjoint/robots)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flexjoint/scenarios)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/plots/plot_sim.py DESTINATION ${CMAKE_INSTALL_DATADIR}/flexjoint)

set(FLEX_PACKAGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/flexjoint)
install(EXPORT flexjoint-targets NAMESPACE flexjoint:: DESTINATION ${FLEX_PACKAGE_CMAKE_DIR} COMPONENT development)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/flexjoint-config.cmake.in ${PROJECT_BINARY_DIR}/flexjoint-config.cmake
                              INSTALL_DESTINATION ${FLEX_PACKAGE_CMAKE_DIR})
# 0.x: a minor version is an API of its own (find_package(flexjoint 0.2) takes 0.2.*, not 0.3).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/flexjoint-config-version.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/flexjoint-config.cmake ${PROJECT_BINARY_DIR}/flexjoint-config-version.cmake
        DESTINATION ${FLEX_PACKAGE_CMAKE_DIR} COMPONENT development)

install(FILES ${PROJECT_SOURCE_DIR}/common/protocol/flexjoint.dbc DESTINATION ${CMAKE_INSTALL_DATADIR}/flexjoint)
# The joint-board images of the cross builds (the m4 and g474 presets), when they were built
# before the install: not built, not installed (OPTIONAL).
set(FLEX_BOARD_IMAGE_DIRS "${PROJECT_SOURCE_DIR}/build/m4/hal;${PROJECT_SOURCE_DIR}/build/g474/hal"
    CACHE STRING "where cmake --install takes the joint-board images from (the cross builds' hal/)")
foreach(dir IN LISTS FLEX_BOARD_IMAGE_DIRS)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flexjoint/images OPTIONAL
          FILES_MATCHING PATTERN "*.elf" PATTERN "*.bin" PATTERN "*.hex" PATTERN "CMakeFiles" EXCLUDE)
endforeach()

# The Debian package: everything above, under /usr.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME flexjoint)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Cartesian impedance control of flexible-joint arms: flexctl, the libraries, the simulator")
set(CPACK_PACKAGE_CONTACT "flexjoint maintainers <flexjoint@localhost>")
set(CPACK_DEBIAN_PACKAGE_SECTION devel)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # flexctl's shared libraries (yaml-cpp, urdfdom ...)
# What a program built against the package needs (the exported targets' dependencies).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4), libyaml-cpp-dev, liburdfdom-dev, libtinyxml2-dev, nlohmann-json3-dev")
if(FLEX_PYTHON)  # the module: built for this Python's ABI, its results numpy arrays
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", python3 (>= ${FLEX_PYTHON_VERSION}~), python3 (<< ${FLEX_PYTHON_VERSION}.99), python3-numpy")
endif()
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
include(CPack)
