# planemap::runtime — what runs on the robot: locate, search, the Ipopt trajectory
# optimisation and the sampler. It links planemap::common and Ipopt and nothing heavier:
# never PCL, CGAL or OpenCV (a test checks its link line). Ipopt is the vendored 3.14
# (runtime/third_party/ipopt, cmake/PlanemapIpopt.cmake), a static library linked in
# privately with its symbols kept inside, so the installed package ships no other library.
include(${PROJECT_SOURCE_DIR}/cmake/PlanemapIpopt.cmake)

planemap_add_library(runtime SHARED SOURCES
  src/plan_status.cpp
  src/locate.cpp
  src/graph_search.cpp
  src/drivable_path.cpp
  src/initial_guess.cpp
  src/speed_limit.cpp
  src/esdf_lookup.cpp
  src/quintic_hermite.cpp
  src/trajectory.cpp
  src/trajectory_check.cpp
  src/ms_problem.cpp
  src/ms_problem_eval.cpp
  src/ms_problem_hessian.cpp
  src/symmetric_abs.cpp
  src/condensed_kkt.cpp
  src/condensed_aug_solver.cpp
  src/mumps_lock.cpp
  src/ipopt_solve.cpp
  src/warm_start.cpp
  src/planner_config.cpp
  src/planner.cpp)
target_link_libraries(planemap_runtime PUBLIC planemap::common PRIVATE planemap_ipopt)
target_link_options(planemap_runtime PRIVATE "LINKER:--exclude-libs,libipopt.a")
planemap_sanitize(planemap_runtime)

# planemap-plan: the CLI. yaml-cpp, CLI11 and nlohmann-json are its own dependencies, not the
# library's.
find_package(yaml-cpp REQUIRED)
find_package(CLI11 QUIET CONFIG)
find_package(nlohmann_json 3 REQUIRED)
add_library(planemap_planner_yaml STATIC tools/planner_config_yaml.cpp)
target_include_directories(planemap_planner_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools)
target_link_libraries(planemap_planner_yaml PUBLIC planemap::runtime PRIVATE yaml-cpp)
planemap_set_warnings(planemap_planner_yaml)
planemap_sanitize(planemap_planner_yaml)
add_executable(planemap-plan tools/planemap_plan_main.cpp)
target_link_libraries(planemap-plan PRIVATE planemap_planner_yaml planemap::runtime nlohmann_json::nlohmann_json)
if(TARGET CLI11::CLI11)
  target_link_libraries(planemap-plan PRIVATE CLI11::CLI11)
endif()
planemap_set_warnings(planemap-plan)
planemap_sanitize(planemap-plan)
install(TARGETS planemap-plan RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The Python bindings (import planemap): a module of their own beside the library.
if(PLANEMAP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
