# cmake -P BuildIpopt.cmake: builds the vendored Ipopt release into PREFIX, once.
#
#   -DTARBALL=...tar.gz -DSHA256=<hex> -DPREFIX=<install folder> -DCC=... -DCXX=... -DFC=...
#   -DJOBS=<n> -DMUMPS_CFLAGS=... -DMUMPS_LFLAGS=... -DLAPACK_LFLAGS=...
#
# PREFIX is complete when it exists: the build runs in a staging folder beside it and the
# finished install is renamed into place in one step, so an interrupted or failed build
# leaves no PREFIX behind (only a staging folder, removed by the next attempt). A lock
# beside PREFIX keeps two builds (two work trees, two configures) from building it at once;
# the second waits and then finds it done.
cmake_minimum_required(VERSION 3.20)

foreach(v TARBALL SHA256 PREFIX CC CXX FC JOBS MUMPS_CFLAGS MUMPS_LFLAGS LAPACK_LFLAGS)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "BuildIpopt.cmake: -D${v}=... is required")
  endif()
endforeach()

if(EXISTS "${PREFIX}/lib/libipopt.a")
  return()
endif()

get_filename_component(parent "${PREFIX}" DIRECTORY)
get_filename_component(name "${PREFIX}" NAME)
file(MAKE_DIRECTORY "${parent}")
file(LOCK "${parent}/${name}.lock" GUARD PROCESS TIMEOUT 7200 RESULT_VARIABLE lock_result)
if(NOT lock_result STREQUAL "0")
  message(FATAL_ERROR "BuildIpopt.cmake: could not lock ${parent}/${name}.lock: ${lock_result}")
endif()
if(EXISTS "${PREFIX}/lib/libipopt.a")  # another build finished it while we waited
  return()
endif()

file(SHA256 "${TARBALL}" actual)
if(NOT actual STREQUAL SHA256)
  message(FATAL_ERROR "BuildIpopt.cmake: ${TARBALL} has SHA-256 ${actual}, expected ${SHA256}")
endif()

# Leftovers of interrupted builds.
file(GLOB stale LIST_DIRECTORIES true "${parent}/${name}.staging-*")
if(stale)
  file(REMOVE_RECURSE ${stale})
endif()
string(RANDOM LENGTH 8 tag)
set(staging "${parent}/${name}.staging-${tag}")
file(MAKE_DIRECTORY "${staging}")
message(STATUS "Ipopt: building the vendored Ipopt 3.14.14 once for this machine (a few minutes on 2 cores)")
message(STATUS "Ipopt: into ${PREFIX}; logs in ${staging}/*.log while it runs")
file(ARCHIVE_EXTRACT INPUT "${TARBALL}" DESTINATION "${staging}")
file(GLOB src LIST_DIRECTORIES true "${staging}/Ipopt-releases-*")
if(NOT IS_DIRECTORY "${src}")
  message(FATAL_ERROR "BuildIpopt.cmake: ${TARBALL} has no Ipopt-releases-* folder")
endif()

# The inner make runs on its own, not as part of the calling make's job server.
set(ENV{MAKEFLAGS} "")
set(ENV{MFLAGS} "")
set(ENV{MAKELEVEL} "")
set(ENV{CC} "${CC}")
set(ENV{CXX} "${CXX}")
set(ENV{F77} "${FC}")
set(flags "-O2 -fPIC -DNDEBUG")
set(ENV{CFLAGS} "${flags}")
set(ENV{CXXFLAGS} "${flags}")
set(ENV{FFLAGS} "-O2 -fPIC")

function(run step log)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY "${src}" RESULT_VARIABLE rc
                  OUTPUT_FILE "${staging}/${log}" ERROR_FILE "${staging}/${log}")
  if(NOT rc STREQUAL "0")
    file(STRINGS "${staging}/${log}" lines)
    list(LENGTH lines n)
    math(EXPR first "${n} - 30")
    if(first LESS 0)
      set(first 0)
    endif()
    list(SUBLIST lines ${first} 30 tail)
    string(REPLACE ";" "\n" tail "${tail}")
    message(FATAL_ERROR "Ipopt: ${step} failed (${rc}); the last lines of ${staging}/${log}:\n${tail}")
  endif()
endfunction()

message(STATUS "Ipopt: configure")
run(configure configure.log ./configure
  --prefix=${PREFIX}
  --enable-static --disable-shared --with-pic
  --disable-java --disable-sipopt --disable-linear-solver-loader --disable-mpiinit
  --without-hsl --without-spral --without-asl --disable-pardisomkl
  "--with-lapack-lflags=${LAPACK_LFLAGS}"
  "--with-mumps-cflags=${MUMPS_CFLAGS}"
  "--with-mumps-lflags=${MUMPS_LFLAGS}")
message(STATUS "Ipopt: make -j${JOBS}")
run(make make.log make -j${JOBS})
run(install install.log make install DESTDIR=${staging}/root)

set(built "${staging}/root${PREFIX}")
if(NOT EXISTS "${built}/lib/libipopt.a" OR NOT EXISTS "${built}/include/coin-or/IpAugSystemSolver.hpp")
  message(FATAL_ERROR "Ipopt: make install left no lib/libipopt.a or include/coin-or/IpAugSystemSolver.hpp in ${built}")
endif()
file(WRITE "${built}/planemap-build.txt"
  "Ipopt 3.14.14 built by planemap's cmake/BuildIpopt.cmake\n"
  "tarball sha256 ${SHA256}\nCC ${CC}\nCXX ${CXX}\nF77 ${FC}\nflags ${flags}\n"
  "MUMPS ${MUMPS_CFLAGS} ${MUMPS_LFLAGS}\nLAPACK ${LAPACK_LFLAGS}\n")
file(RENAME "${built}" "${PREFIX}")
file(REMOVE_RECURSE "${staging}")
message(STATUS "Ipopt: done, ${PREFIX}")
