# The Python bindings: the package `planemap` (planemap/*.py) around the extension module
# planemap._planemap (pybind11). The module links planemap::runtime and, when the compiler is
# built, planemap::compiler for compile(); without it compile() raises CompilerUnavailable.
# The runtime library itself stays as it is: nothing here links into it.
#
# Build tree: ${PROJECT_BINARY_DIR}/python/planemap (PYTHONPATH=build/python).
# Installed: ${PLANEMAP_PYTHON_INSTALL_DIR}/planemap under the prefix
# (PYTHONPATH=PREFIX/lib/python3/dist-packages by default).
#
# Debian's python3 by default: setup-deps installs numpy and pytest for it (python3-numpy,
# python3-pytest), not for another python3 that may come first on PATH (pyenv, conda).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The python3 the bindings are built and tested for")
endif()
find_package(Python 3.7 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 2.6 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "The Python bindings need pybind11 (Debian: pybind11-dev; scripts/setup-deps installs it), "
                      "or configure with -DPLANEMAP_BUILD_PYTHON=OFF")
endif()

# lib/python3/dist-packages whatever the library folder: with the prefix /usr that is where
# Debian's python3 looks already.
set(PLANEMAP_PYTHON_INSTALL_DIR "lib/python3/dist-packages"
    CACHE STRING "Where the package planemap is installed, relative to the prefix")
set(PLANEMAP_PYTHON_BUILD_DIR "${PROJECT_BINARY_DIR}/python" CACHE INTERNAL "")

# NO_EXTRAS: no link-time optimisation (slow on two cores, and the module is thin).
pybind11_add_module(planemap_python MODULE NO_EXTRAS planemap_module.cpp)
planemap_set_warnings(planemap_python)
set_target_properties(planemap_python PROPERTIES
  OUTPUT_NAME _planemap
  LIBRARY_OUTPUT_DIRECTORY "${PLANEMAP_PYTHON_BUILD_DIR}/planemap")
target_link_libraries(planemap_python PRIVATE planemap::runtime planemap_planner_yaml)
if(TARGET planemap_compiler)
  target_link_libraries(planemap_python PRIVATE planemap::compiler)
  target_compile_definitions(planemap_python PRIVATE PLANEMAP_PY_WITH_COMPILER)
endif()
# Installed: lib/python3/dist-packages/planemap/_planemap*.so finds lib/libplanemap_*.so.
file(RELATIVE_PATH planemap_py_to_lib "/${PLANEMAP_PYTHON_INSTALL_DIR}/planemap" "/${CMAKE_INSTALL_LIBDIR}")
set_target_properties(planemap_python PROPERTIES INSTALL_RPATH "$ORIGIN/${planemap_py_to_lib}")

# The pure-Python files, copied beside the module in the build tree on every build.
set(planemap_py_sources planemap/__init__.py planemap/_errors.py)
add_custom_target(planemap_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory "${PLANEMAP_PYTHON_BUILD_DIR}/planemap"
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${planemap_py_sources} "${PLANEMAP_PYTHON_BUILD_DIR}/planemap/"
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  SOURCES ${planemap_py_sources})

install(TARGETS planemap_python LIBRARY DESTINATION "${PLANEMAP_PYTHON_INSTALL_DIR}/planemap")
install(FILES ${planemap_py_sources} DESTINATION "${PLANEMAP_PYTHON_INSTALL_DIR}/planemap")
