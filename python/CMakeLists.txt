# The Python module flexjoint: the C++ extension _flexjoint (pybind11, from Debian's pybind11-dev)
# and the package around it. In the build tree it is build/host/python/flexjoint (PYTHONPATH=
# build/host/python); installed, PREFIX/lib/python3/dist-packages/flexjoint, where Debian's
# /usr/bin/python3 finds it under /usr (the .deb) and PYTHONPATH points for another prefix.
set(Python_EXECUTABLE /usr/bin/python3)  # Debian's interpreter, the one the tests call (not a pyenv shim)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimization (a serial LTO link of the whole library per build; the
# module's calls are into the libraries, which are optimized already).
pybind11_add_module(_flexjoint MODULE NO_EXTRAS src/module.cpp src/python_inputs.cpp src/robot_bindings.cpp src/model_bindings.cpp src/design_bindings.cpp
                    src/simulation_bindings.cpp src/trace_bindings.cpp)
target_link_libraries(_flexjoint PRIVATE flex_scenarios flex_api flex_trace flex_robot flex_design flex_model)
flex_warnings(_flexjoint)
set(FLEX_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/flexjoint)
set_target_properties(_flexjoint PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FLEX_PYTHON_PACKAGE_DIR})
configure_file(flexjoint/__init__.py ${FLEX_PYTHON_PACKAGE_DIR}/__init__.py @ONLY)
set(FLEX_PYTHON_DIR ${CMAKE_CURRENT_BINARY_DIR} CACHE INTERNAL "where the built module's package lies (PYTHONPATH)")
set(FLEX_PYTHON_VERSION "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}" CACHE INTERNAL "the Python the module is built for (the .deb's Depends)")

set(FLEX_PYTHON_INSTALL_DIR lib/python3/dist-packages/flexjoint)  # Debian's layout for /usr/bin/python3
install(TARGETS _flexjoint LIBRARY DESTINATION ${FLEX_PYTHON_INSTALL_DIR})
install(FILES ${FLEX_PYTHON_PACKAGE_DIR}/__init__.py DESTINATION ${FLEX_PYTHON_INSTALL_DIR})
