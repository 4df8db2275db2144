# The Python module `baleka` (pybind11) for Debian's own /usr/bin/python3: the compiled part
# `baleka._core` and the pure-Python package around it, laid out in build/python/baleka so that
# PYTHONPATH=build/python imports it, and installed where that interpreter looks.
set(BALEKA_PY_SOURCES src/scenario_run.cpp src/controller.cpp src/simulator.cpp src/env.cpp
  src/kinematics.cpp src/pclink.cpp src/drive.cpp)
# The bindings as a library: the module links it, and so does bench/ (to time a Python
# controller's call in an embedded interpreter).
add_library(baleka_python_bindings STATIC ${BALEKA_PY_SOURCES})
set_target_properties(baleka_python_bindings PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden)
target_include_directories(baleka_python_bindings PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(baleka_python_bindings PUBLIC baleka pybind11::headers Python::NumPy
  PRIVATE baleka_warnings)

set(BALEKA_PY_PACKAGE ${CMAKE_BINARY_DIR}/python/baleka)
pybind11_add_module(baleka_python MODULE NO_EXTRAS src/module.cpp)
set_target_properties(baleka_python PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${BALEKA_PY_PACKAGE})
target_link_libraries(baleka_python PRIVATE baleka_python_bindings baleka_warnings
  -Wl,--whole-archive baleka_examples -Wl,--no-whole-archive)

file(GLOB BALEKA_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/baleka/*.py)
add_custom_target(baleka_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${BALEKA_PY_PACKAGE}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${BALEKA_PY_FILES} ${BALEKA_PY_PACKAGE}
  DEPENDS ${BALEKA_PY_FILES} COMMENT "Python package files into build/python/baleka")
add_dependencies(baleka_python baleka_python_files)

# Installed into the interpreter's own site directory under the prefix
# (/usr/local/lib/python3.X/dist-packages for the default prefix, on Debian's sys.path).
set(BALEKA_PYTHON_INSTALL_DIR
  "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
  CACHE STRING "Where `cmake --install` puts the Python package, relative to the prefix")
file(RELATIVE_PATH BALEKA_PY_TO_LIB "${CMAKE_INSTALL_PREFIX}/${BALEKA_PYTHON_INSTALL_DIR}/baleka"
  "${CMAKE_INSTALL_FULL_LIBDIR}")
set_target_properties(baleka_python PROPERTIES INSTALL_RPATH "$ORIGIN/${BALEKA_PY_TO_LIB}")
install(TARGETS baleka_python LIBRARY DESTINATION ${BALEKA_PYTHON_INSTALL_DIR}/baleka)
install(FILES ${BALEKA_PY_FILES} DESTINATION ${BALEKA_PYTHON_INSTALL_DIR}/baleka)
