# planemap::compiler — Alg. 1 of the paper, stage by stage — and the planemapc CLI.
# Shared, so that its PCL, CGAL and OpenCV dependencies stay private to it.
find_package(PCL 1.10 REQUIRED COMPONENTS common search kdtree filters features segmentation)
find_package(CGAL REQUIRED)
# OpenCV from Debian's per-module -dev packages, which ship no CMake config.
find_path(PLANEMAP_OPENCV_INCLUDE_DIR opencv2/imgproc.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(PLANEMAP_OPENCV_CORE opencv_core REQUIRED)
find_library(PLANEMAP_OPENCV_IMGPROC opencv_imgproc REQUIRED)
find_library(PLANEMAP_OPENCV_IMGCODECS opencv_imgcodecs REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 QUIET CONFIG)

planemap_add_library(compiler SHARED SOURCES
  src/cloud_io.cpp
  src/sha256.cpp
  src/preanalyse.cpp
  src/gravity.cpp
  src/level_layers.cpp
  src/region_growing.cpp
  src/plane_fit.cpp
  src/ramp_creases.cpp
  src/classify_planes.cpp
  src/stair_flights.cpp
  src/stair_shapes.cpp
  src/stair_chains.cpp
  src/stair_sawtooth.cpp
  src/terrace_ramps.cpp
  src/boundary.cpp
  src/connect.cpp
  src/obstacle_points.cpp
  src/ceilings.cpp
  src/rasterise.cpp
  src/esdf.cpp
  src/plane_graph.cpp
  src/pipeline.cpp
  src/config_yaml.cpp
  src/render.cpp
  src/render_overview.cpp
  src/render_speed.cpp
  src/ply_export.cpp
  src/trajectory_file.cpp
  src/report_html.cpp
  src/file_output.cpp)
target_include_directories(planemap_compiler SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${PLANEMAP_OPENCV_INCLUDE_DIR})
target_compile_definitions(planemap_compiler PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(planemap_compiler
  PUBLIC planemap::common
  PRIVATE planemap::crypto ${PCL_LIBRARIES} CGAL::CGAL ${PLANEMAP_OPENCV_IMGCODECS} ${PLANEMAP_OPENCV_IMGPROC} ${PLANEMAP_OPENCV_CORE} yaml-cpp
          nlohmann_json::nlohmann_json)

include(${PROJECT_SOURCE_DIR}/cmake/PlanemapThreejs.cmake)
target_compile_definitions(planemap_compiler PRIVATE
  PLANEMAP_THREEJS_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/planemap/threejs")
if(PLANEMAP_THREEJS_DIR)
  target_compile_definitions(planemap_compiler PRIVATE PLANEMAP_THREEJS_BUILD_DIR="${PLANEMAP_THREEJS_DIR}")
  install(FILES "${PLANEMAP_THREEJS_DIR}/three.min.js" "${PLANEMAP_THREEJS_DIR}/OrbitControls.js" "${PLANEMAP_THREEJS_DIR}/LICENSE"
          DESTINATION "${CMAKE_INSTALL_DATADIR}/planemap/threejs")
endif()

# planemapc batch's logic (manifests, shards, the cache rule, summaries), apart from its CLI
# glue so that tests/test_batch.cpp links it.
add_library(planemap_batch STATIC src/error_hints.cpp src/batch_manifest.cpp src/batch_checks.cpp src/batch_run.cpp src/batch_summary.cpp)
target_include_directories(planemap_batch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(planemap_batch PUBLIC planemap_compiler PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
planemap_set_warnings(planemap_batch)

add_executable(planemapc src/planemapc_main.cpp src/planemapc_explain.cpp src/planemapc_diff.cpp src/planemapc_batch.cpp)
target_link_libraries(planemapc PRIVATE planemap_compiler planemap_batch nlohmann_json::nlohmann_json)
if(TARGET CLI11::CLI11)
  target_link_libraries(planemapc PRIVATE CLI11::CLI11)
endif()
set_target_properties(planemapc PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
planemap_set_warnings(planemapc)

install(TARGETS planemapc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
