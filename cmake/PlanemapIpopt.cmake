# planemap_ipopt: the vendored Ipopt 3.14.14 (runtime/third_party/ipopt) as a static,
# position-independent library, built with its own autotools against Debian's sequential
# MUMPS and reference BLAS/LAPACK by cmake/BuildIpopt.cmake, once per machine, into
#   ${PLANEMAP_IPOPT_CACHE_DIR}/ipopt-3.14.14-<key>
# (PLANEMAP_IPOPT_CACHE_DIR defaults to ${XDG_CACHE_HOME:-~/.cache}/planemap). The key hashes
# everything the build depends on: the tarball, the build script, the compilers and the MUMPS
# library, so a changed toolchain builds a new prefix and an unchanged one, from any clone,
# reuses the old. Only the include folder of that prefix is put on the compile line (as a
# system include, after the project's own), so Debian's Ipopt 3.11 headers in
# /usr/include/coin can never be picked up; no pkg-config lookup of ipopt is made.
#
# An INTERFACE target (not exported): link it PRIVATE into a shared library only.

set(PLANEMAP_IPOPT_VERSION 3.14.14)
set(PLANEMAP_IPOPT_TARBALL "${PROJECT_SOURCE_DIR}/runtime/third_party/ipopt/Ipopt-releases-${PLANEMAP_IPOPT_VERSION}.tar.gz")
set(PLANEMAP_IPOPT_SHA256 cc5e79c56fd7b2bd3419420372bcf68f2c919ef80f6755896e5cd4fe9fbbddb4)
set(PLANEMAP_IPOPT_SCRIPT "${CMAKE_CURRENT_LIST_DIR}/BuildIpopt.cmake")

if(DEFINED ENV{XDG_CACHE_HOME} AND NOT "$ENV{XDG_CACHE_HOME}" STREQUAL "")
  set(_planemap_cache_root "$ENV{XDG_CACHE_HOME}")
else()
  set(_planemap_cache_root "$ENV{HOME}/.cache")
endif()
set(PLANEMAP_IPOPT_CACHE_DIR "${_planemap_cache_root}/planemap" CACHE PATH
    "Where the vendored Ipopt is built once and reused (a folder per toolchain)")
set(PLANEMAP_IPOPT_JOBS 2 CACHE STRING "Parallel jobs of the one-time Ipopt build")

find_program(PLANEMAP_FORTRAN_COMPILER NAMES gfortran f95 f77 REQUIRED)
find_library(PLANEMAP_DMUMPS_SEQ dmumps_seq REQUIRED)
find_library(PLANEMAP_MUMPS_COMMON_SEQ mumps_common_seq REQUIRED)
find_library(PLANEMAP_PORD_SEQ pord_seq REQUIRED)
find_library(PLANEMAP_MPISEQ_SEQ mpiseq_seq REQUIRED)
find_path(PLANEMAP_MUMPS_SEQ_INCLUDE mpi.h PATHS /usr/include/mumps_seq NO_DEFAULT_PATH REQUIRED)
find_package(LAPACK REQUIRED)

execute_process(COMMAND "${PLANEMAP_FORTRAN_COMPILER}" --version OUTPUT_VARIABLE _fc_version ERROR_QUIET)
string(REGEX REPLACE "\n.*" "" _fc_version "${_fc_version}")
file(REAL_PATH "${PLANEMAP_DMUMPS_SEQ}" _mumps_real)
file(SHA256 "${PLANEMAP_IPOPT_SCRIPT}" _script_sha)
string(SHA256 _key "${PLANEMAP_IPOPT_SHA256};${_script_sha};${CMAKE_C_COMPILER};${CMAKE_C_COMPILER_VERSION};${CMAKE_CXX_COMPILER};${CMAKE_CXX_COMPILER_VERSION};${PLANEMAP_FORTRAN_COMPILER};${_fc_version};${_mumps_real};${LAPACK_LIBRARIES}")
string(SUBSTRING "${_key}" 0 16 _key)
set(PLANEMAP_IPOPT_PREFIX "${PLANEMAP_IPOPT_CACHE_DIR}/ipopt-${PLANEMAP_IPOPT_VERSION}-${_key}")
set(PLANEMAP_IPOPT_LIBRARY "${PLANEMAP_IPOPT_PREFIX}/lib/libipopt.a")

set(_mumps_cflags "-I${PLANEMAP_MUMPS_SEQ_INCLUDE}")
set(_mumps_lflags "-ldmumps_seq -lmumps_common_seq -lpord_seq -lmpiseq_seq")
list(JOIN LAPACK_LIBRARIES " " _lapack_lflags)
set(_stamp "${CMAKE_BINARY_DIR}/ipopt-${PLANEMAP_IPOPT_VERSION}-${_key}.stamp")
if(EXISTS "${PLANEMAP_IPOPT_LIBRARY}")
  message(STATUS "Ipopt ${PLANEMAP_IPOPT_VERSION} (vendored): reusing ${PLANEMAP_IPOPT_PREFIX}")
else()
  message(STATUS "Ipopt ${PLANEMAP_IPOPT_VERSION} (vendored): not built yet for this toolchain; the build makes ${PLANEMAP_IPOPT_PREFIX} once (a few minutes)")
endif()
add_custom_command(OUTPUT "${_stamp}"
  COMMAND "${CMAKE_COMMAND}"
          "-DTARBALL=${PLANEMAP_IPOPT_TARBALL}" "-DSHA256=${PLANEMAP_IPOPT_SHA256}" "-DPREFIX=${PLANEMAP_IPOPT_PREFIX}"
          "-DCC=${CMAKE_C_COMPILER}" "-DCXX=${CMAKE_CXX_COMPILER}" "-DFC=${PLANEMAP_FORTRAN_COMPILER}"
          "-DJOBS=${PLANEMAP_IPOPT_JOBS}" "-DMUMPS_CFLAGS=${_mumps_cflags}" "-DMUMPS_LFLAGS=${_mumps_lflags}"
          "-DLAPACK_LFLAGS=${_lapack_lflags}" -P "${PLANEMAP_IPOPT_SCRIPT}"
  COMMAND "${CMAKE_COMMAND}" -E touch "${_stamp}"
  DEPENDS "${PLANEMAP_IPOPT_TARBALL}" "${PLANEMAP_IPOPT_SCRIPT}"
  BYPRODUCTS "${PLANEMAP_IPOPT_LIBRARY}"
  COMMENT "Ipopt ${PLANEMAP_IPOPT_VERSION} (vendored): in the cache, or built once into it"
  VERBATIM)
add_custom_target(planemap_ipopt_build DEPENDS "${_stamp}")

add_library(planemap_ipopt INTERFACE)
add_dependencies(planemap_ipopt planemap_ipopt_build)
target_include_directories(planemap_ipopt SYSTEM INTERFACE "${PLANEMAP_IPOPT_PREFIX}/include/coin-or")
target_link_libraries(planemap_ipopt INTERFACE
  "${PLANEMAP_IPOPT_LIBRARY}"
  "${PLANEMAP_DMUMPS_SEQ}" "${PLANEMAP_MUMPS_COMMON_SEQ}" "${PLANEMAP_PORD_SEQ}" "${PLANEMAP_MPISEQ_SEQ}"
  ${LAPACK_LIBRARIES} ${CMAKE_DL_LIBS} m)
