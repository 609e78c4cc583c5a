find_package(GTest REQUIRED)
include(GoogleTest)

set(PLANEMAP_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Real point clouds (../shared/data)")

function(planemap_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    PLANEMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    PLANEMAP_BINARY_DIR="${PROJECT_BINARY_DIR}"
    PLANEMAP_SHARED_DATA_DIR="${PLANEMAP_SHARED_DATA_DIR}")
  planemap_set_warnings(${name})
  planemap_sanitize(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()

planemap_add_test(test_map_io SOURCES test_map_io.cpp test_support.cpp LIBS planemap::common hdf5::hdf5)
planemap_add_test(test_map_integrity SOURCES test_map_integrity.cpp test_support.cpp LIBS planemap::common hdf5::hdf5)
planemap_add_test(test_map_signing SOURCES test_map_signing.cpp test_support.cpp LIBS planemap::common planemap::crypto)
planemap_add_test(test_map_layout SOURCES test_map_layout.cpp LIBS planemap::common)
planemap_add_test(test_map_hostile SOURCES test_map_hostile.cpp test_support.cpp LIBS planemap::common hdf5::hdf5)
planemap_add_test(test_map_validate SOURCES test_map_validate.cpp test_support.cpp LIBS planemap::common)
planemap_add_test(test_geometry SOURCES test_geometry.cpp LIBS planemap::common)
planemap_add_test(test_grid_search SOURCES test_grid_search.cpp LIBS planemap::common)
planemap_add_test(test_scenes SOURCES test_scenes.cpp LIBS planemap_scenes)
planemap_add_test(test_random_building SOURCES test_random_building.cpp LIBS planemap_scenes)

# The include rules (docs/architecture.md): libsodium in crypto/ alone, common on Eigen + HDF5.
add_test(NAME dependency_rules COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/check_dependency_rules.sh" "${PROJECT_SOURCE_DIR}")

# Command-line behaviour and the installed package, as a user meets them.
add_test(NAME cli_scenes COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_scenes_cli.sh" $<TARGET_FILE:planemap-scenes>)
add_test(NAME install_consumer COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.sh"
         "${PROJECT_BINARY_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/consumer")
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)

if(TARGET planemap_compiler)
  find_package(PCL 1.10 REQUIRED COMPONENTS common io)
  planemap_add_test(test_compiler_scenes SOURCES test_compiler_scenes.cpp scene_truth.cpp test_support.cpp
                    LIBS planemap::compiler planemap_scenes)
  planemap_add_test(test_esdf SOURCES test_esdf.cpp LIBS planemap::compiler)
  planemap_add_test(test_compiler_gravity SOURCES test_compiler_gravity.cpp LIBS planemap::compiler planemap_scenes)
  planemap_add_test(test_compiler_extent SOURCES test_compiler_extent.cpp LIBS planemap::compiler)
  planemap_add_test(test_terrace_ramps SOURCES test_terrace_ramps.cpp LIBS planemap::compiler)
  planemap_add_test(test_ramp_creases SOURCES test_ramp_creases.cpp LIBS planemap::compiler)
  planemap_add_test(test_sparse_slabs SOURCES test_sparse_slabs.cpp LIBS planemap::compiler planemap_scenes)
  planemap_add_test(test_stair_extension SOURCES test_stair_extension.cpp LIBS planemap::compiler)
  target_include_directories(test_stair_extension PRIVATE ${PROJECT_SOURCE_DIR}/compiler/src)
  planemap_add_test(test_stair_sawtooth SOURCES test_stair_sawtooth.cpp ${PROJECT_SOURCE_DIR}/compiler/src/stair_sawtooth.cpp)
  target_include_directories(test_stair_sawtooth PRIVATE ${PROJECT_SOURCE_DIR}/compiler/src)
  planemap_add_test(test_compiler_config SOURCES test_compiler_config.cpp LIBS planemap::compiler)
  planemap_add_test(test_cloud_io SOURCES test_cloud_io.cpp test_support.cpp LIBS planemap::compiler ${PCL_LIBRARIES})
  target_include_directories(test_cloud_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  planemap_add_test(test_real_data SOURCES test_real_data.cpp LIBS planemap::compiler)
  planemap_add_test(test_render SOURCES test_render.cpp test_support.cpp
                    LIBS planemap::compiler ${PLANEMAP_OPENCV_IMGCODECS} ${PLANEMAP_OPENCV_CORE})
  target_include_directories(test_render SYSTEM PRIVATE ${PLANEMAP_OPENCV_INCLUDE_DIR})
  add_test(NAME cli_planemapc COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_planemapc_cli.sh"
           $<TARGET_FILE:planemapc> $<TARGET_FILE:planemap-scenes>)
  set_tests_properties(cli_planemapc PROPERTIES TIMEOUT 600)
  planemap_add_test(test_batch SOURCES test_batch.cpp LIBS planemap_batch)
  add_test(NAME cli_planemapc_batch COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_batch_cli.sh"
           $<TARGET_FILE:planemapc> $<TARGET_FILE:planemap-scenes>)
  set_tests_properties(cli_planemapc_batch PROPERTIES TIMEOUT 300)
endif()

if(TARGET planemap_compiler)
  add_executable(planemap-bench-compile bench/bench_compile.cpp)
  target_link_libraries(planemap-bench-compile PRIVATE planemap::compiler planemap_scenes)
  planemap_set_warnings(planemap-bench-compile)
  if(TARGET planemap_runtime)
    # The generalisation sweep over random buildings, shared by its test and its benchmark.
    add_library(planemap_sweep STATIC sweep_eval.cpp)
    target_include_directories(planemap_sweep PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(planemap_sweep PUBLIC planemap::runtime planemap::compiler planemap_scenes)
    planemap_set_warnings(planemap_sweep)
    add_executable(planemap-bench-generalise bench/bench_generalise.cpp)
    target_link_libraries(planemap-bench-generalise PRIVATE planemap_sweep)
    planemap_set_warnings(planemap-bench-generalise)
    planemap_add_test(test_generalise SOURCES test_generalise.cpp LIBS planemap_sweep TIMEOUT 2400)
    planemap_add_test(test_compiler_layers SOURCES test_compiler_layers.cpp LIBS planemap_sweep)
    planemap_add_test(test_compiler_stairs SOURCES test_compiler_stairs.cpp LIBS planemap_sweep TIMEOUT 2400)
    add_executable(planemap-bench-plan bench/bench_plan.cpp route_scenes.cpp)
    target_include_directories(planemap-bench-plan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(planemap-bench-plan PRIVATE planemap::runtime planemap::compiler planemap_scenes)
    planemap_set_warnings(planemap-bench-plan)
    # The soak (docs/reliability.md): threads planning random queries with deadlines, cancels
    # and replans, every ok result checked at 50 Hz; its short run is a test (no timing asserted).
    add_executable(planemap-bench-soak bench/bench_soak.cpp)
    target_link_libraries(planemap-bench-soak PRIVATE planemap::runtime planemap::compiler planemap_scenes)
    planemap_set_warnings(planemap-bench-soak)
    planemap_sanitize(planemap-bench-soak)
    add_test(NAME RuntimeSoakShort COMMAND planemap-bench-soak --seconds 20 --threads 2 --check)
    set_tests_properties(RuntimeSoakShort PROPERTIES TIMEOUT 300)
  endif()
endif()

if(TARGET planemap_runtime)
  planemap_add_test(test_ms_problem SOURCES test_ms_problem.cpp ms_fixture.cpp allocation_counter.cpp LIBS planemap::runtime)
  planemap_add_test(test_condensed_kkt SOURCES test_condensed_kkt.cpp ms_fixture.cpp allocation_counter.cpp LIBS planemap::runtime)
  planemap_add_test(test_drivable_path SOURCES test_drivable_path.cpp LIBS planemap::runtime)
  add_executable(runtime_link_probe runtime_link_probe.cpp)
  target_link_libraries(runtime_link_probe PRIVATE planemap::runtime)
  add_test(NAME runtime_links_no_compiler_libraries
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/check_runtime_links.sh" $<TARGET_FILE:runtime_link_probe>)
  add_test(NAME runtime_library_links_no_compiler_libraries
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/check_runtime_links.sh" $<TARGET_FILE:planemap_runtime>)
  add_test(NAME runtime_uses_vendored_ipopt
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/check_vendored_ipopt.sh" $<TARGET_FILE:planemap_runtime>)
  add_test(NAME planemap_plan_links_no_compiler_libraries
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/check_runtime_links.sh" $<TARGET_FILE:planemap-plan>)
  if(TARGET planemap_compiler)
    planemap_add_test(test_runtime_search SOURCES test_runtime_search.cpp compiled_scene.cpp
                      LIBS planemap::runtime planemap::compiler planemap_scenes)
    planemap_add_test(test_runtime_routes SOURCES test_runtime_routes.cpp compiled_scene.cpp plan_checks.cpp route_scenes.cpp
                      LIBS planemap::runtime planemap::compiler planemap_scenes)
    planemap_add_test(test_runtime_replan SOURCES test_runtime_replan.cpp compiled_scene.cpp plan_checks.cpp
                      LIBS planemap::runtime planemap::compiler planemap_scenes)
    target_include_directories(test_runtime_replan PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
    planemap_add_test(test_runtime_narrow SOURCES test_runtime_narrow.cpp LIBS planemap_sweep)
    planemap_add_test(test_map_explain SOURCES test_map_explain.cpp compiled_scene.cpp
                      LIBS planemap::runtime planemap::compiler planemap_scenes)
    planemap_add_test(test_map_diff SOURCES test_map_diff.cpp compiled_scene.cpp
                      LIBS planemap::runtime planemap::compiler planemap_scenes)
    planemap_add_test(test_runtime_plan SOURCES test_runtime_plan.cpp compiled_scene.cpp plan_checks.cpp
                      LIBS planemap::runtime planemap::compiler planemap_scenes)
    planemap_add_test(test_runtime_robustness SOURCES test_runtime_robustness.cpp compiled_scene.cpp plan_checks.cpp
                      LIBS planemap::runtime planemap::compiler planemap_scenes)
    planemap_add_test(test_runtime_deadline SOURCES test_runtime_deadline.cpp compiled_scene.cpp plan_checks.cpp
                      LIBS planemap::runtime planemap::compiler planemap_scenes)
    target_include_directories(test_runtime_deadline PRIVATE ${PROJECT_SOURCE_DIR}/runtime/src)
    add_test(NAME cli_planemap_plan COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_plan_cli.sh"
             $<TARGET_FILE:planemap-plan> $<TARGET_FILE:planemapc> $<TARGET_FILE:planemap-scenes>
             "${PROJECT_SOURCE_DIR}/docs")
    set_tests_properties(cli_planemap_plan PROPERTIES TIMEOUT 600)
    add_test(NAME report_in_headless_chromium COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_report.sh"
             $<TARGET_FILE:planemapc> $<TARGET_FILE:planemap-plan> $<TARGET_FILE:planemap-scenes>
             "${CMAKE_CURRENT_BINARY_DIR}/report_screenshot.png")
    set_tests_properties(report_in_headless_chromium PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  endif()
endif()

# The Python bindings (runtime/python), with pytest: the API against the programs, every named
# query against planemap-plan, and the installed package. Each suite has its own --basetemp
# (pytest empties it first), so that ctest -j runs them side by side safely.
if(TARGET planemap_python)
  set(planemap_pytest_env
    "PYTHONPATH=${PLANEMAP_PYTHON_BUILD_DIR}"
    "PYTHONDONTWRITEBYTECODE=1"
    "PLANEMAP_PLAN=$<TARGET_FILE:planemap-plan>"
    "PLANEMAP_SCENES=$<TARGET_FILE:planemap-scenes>"
    "PLANEMAP_BUILD_DIR=${PROJECT_BINARY_DIR}"
    "PLANEMAP_PYTHON_INSTALL_DIR=${PLANEMAP_PYTHON_INSTALL_DIR}")
  if(TARGET planemapc)
    list(APPEND planemap_pytest_env "PLANEMAPC=$<TARGET_FILE:planemapc>")
  endif()
  foreach(suite api matches_cpp install)
    add_test(NAME python_${suite}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     --basetemp "${CMAKE_CURRENT_BINARY_DIR}/pytest_${suite}"
                     "${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py")
    set_tests_properties(python_${suite} PROPERTIES ENVIRONMENT "${planemap_pytest_env}" TIMEOUT 900)
  endforeach()
  # The example of docs/python.md runs as written (it needs the compiler, h5py and matplotlib).
  if(TARGET planemap_compiler)
    add_test(NAME python_example
             COMMAND ${Python_EXECUTABLE} "${PROJECT_SOURCE_DIR}/docs/python_example.py"
                     "${CMAKE_CURRENT_BINARY_DIR}/python_example" --scenes $<TARGET_FILE:planemap-scenes>)
    set_tests_properties(python_example PROPERTIES ENVIRONMENT "${planemap_pytest_env}" TIMEOUT 600)
  endif()
endif()
