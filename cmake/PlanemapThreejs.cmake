# three.js for `planemapc report`, fetched from the npm registry at configure time (once per
# build folder) and inlined into every report, so a report never loads anything at view time.
# Sets PLANEMAP_THREEJS_DIR (holding three.min.js, OrbitControls.js, LICENSE) when it worked.
set(PLANEMAP_THREEJS_VERSION 0.147.0)  # the last release with build/three.min.js and examples/js
set(_dir "${CMAKE_BINARY_DIR}/third_party/three-${PLANEMAP_THREEJS_VERSION}")
if(NOT EXISTS "${_dir}/three.min.js" OR NOT EXISTS "${_dir}/OrbitControls.js")
  find_program(PLANEMAP_NPM npm)
  if(PLANEMAP_NPM)
    message(STATUS "Fetching three.js ${PLANEMAP_THREEJS_VERSION} from the npm registry")
    file(REMOVE_RECURSE "${_dir}/pack")
    file(MAKE_DIRECTORY "${_dir}/pack")
    execute_process(COMMAND "${PLANEMAP_NPM}" pack "three@${PLANEMAP_THREEJS_VERSION}" --silent
                    WORKING_DIRECTORY "${_dir}/pack" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_VARIABLE _err TIMEOUT 600)
    if(_rc EQUAL 0)
      execute_process(COMMAND "${CMAKE_COMMAND}" -E tar xzf "three-${PLANEMAP_THREEJS_VERSION}.tgz"
                              package/build/three.min.js package/examples/js/controls/OrbitControls.js package/LICENSE
                      WORKING_DIRECTORY "${_dir}/pack" RESULT_VARIABLE _rc)
    endif()
    if(_rc EQUAL 0)
      file(COPY "${_dir}/pack/package/build/three.min.js" "${_dir}/pack/package/examples/js/controls/OrbitControls.js"
                "${_dir}/pack/package/LICENSE" DESTINATION "${_dir}")
    else()
      message(WARNING "could not fetch three.js from the npm registry (${_err}); planemapc report will refuse to run")
    endif()
    file(REMOVE_RECURSE "${_dir}/pack")
  else()
    message(WARNING "npm not found: three.js is not fetched and planemapc report will refuse to run (scripts/setup-deps installs npm)")
  endif()
endif()
if(EXISTS "${_dir}/three.min.js" AND EXISTS "${_dir}/OrbitControls.js")
  set(PLANEMAP_THREEJS_DIR "${_dir}")
endif()
