cmake_minimum_required(VERSION 3.20)
project(planemap VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(BUILD_TESTING "Build the tests" ON)
option(PLANEMAP_BUILD_COMPILER "Build planemapc (needs PCL, CGAL, OpenCV)" ON)
option(PLANEMAP_BUILD_RUNTIME "Build the runtime planner (needs Ipopt)" ON)
option(PLANEMAP_BUILD_PYTHON "Build the Python bindings (import planemap; needs pybind11, runtime/python)" ON)
option(PLANEMAP_FUZZ "Build the libFuzzer targets of fuzz/ (clang only; scripts/fuzz)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(GNUInstallDirs)
include(cmake/PlanemapWarnings.cmake)
include(cmake/PlanemapLibrary.cmake)
include(cmake/PlanemapSanitize.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX)

set(PLANEMAP_SCHEMA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/schemas")

add_subdirectory(crypto)
add_subdirectory(common)
if(PLANEMAP_FUZZ)
  add_subdirectory(fuzz)
endif()
add_subdirectory(maps)
if(PLANEMAP_BUILD_COMPILER AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/compiler/CMakeLists.txt")
  add_subdirectory(compiler)
endif()
if(PLANEMAP_BUILD_RUNTIME AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/runtime/CMakeLists.txt")
  add_subdirectory(runtime)
endif()

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()

# Package config so that a user's project can find_package(planemap).
include(CMakePackageConfigHelpers)
set(PLANEMAP_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/planemap")
install(EXPORT planemapTargets NAMESPACE planemap:: DESTINATION "${PLANEMAP_CMAKE_DIR}")
configure_package_config_file(cmake/planemapConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/planemapConfig.cmake"
  INSTALL_DESTINATION "${PLANEMAP_CMAKE_DIR}")
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/planemapConfigVersion.cmake"
  COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/planemapConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/planemapConfigVersion.cmake"
        DESTINATION "${PLANEMAP_CMAKE_DIR}")
