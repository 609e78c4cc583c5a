# planemap-scenes: the synthetic scene generator. Its scene descriptions (scenes/*.yaml) are
# compiled in, so the binary works from anywhere.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 QUIET CONFIG)

file(GLOB PLANEMAP_SCENE_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/scenes/*.yaml")
list(SORT PLANEMAP_SCENE_FILES)
set(PLANEMAP_SCENE_ENTRIES "")
foreach(scene_file IN LISTS PLANEMAP_SCENE_FILES)
  get_filename_component(scene_name "${scene_file}" NAME_WE)
  file(READ "${scene_file}" scene_text)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${scene_file}")
  string(APPEND PLANEMAP_SCENE_ENTRIES "    {\"${scene_name}\", R\"PMSCENE(${scene_text})PMSCENE\"},\n")
endforeach()
configure_file(src/builtin_scenes.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/builtin_scenes.cpp" @ONLY)

add_library(planemap_scenes STATIC
  src/scene_yaml.cpp
  src/scene_geometry.cpp
  src/scene_solids.cpp
  src/scan_visibility.cpp
  src/scene_sampler.cpp
  src/ground_truth.cpp
  src/scene_output.cpp
  src/random_cores.cpp
  src/random_building.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/builtin_scenes.cpp")
target_include_directories(planemap_scenes PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
find_package(Threads REQUIRED)
target_link_libraries(planemap_scenes PUBLIC planemap::common PRIVATE yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
planemap_set_warnings(planemap_scenes)

add_executable(planemap-scenes src/main.cpp)
target_link_libraries(planemap-scenes PRIVATE planemap_scenes)
if(TARGET CLI11::CLI11)
  target_link_libraries(planemap-scenes PRIVATE CLI11::CLI11)
endif()
planemap_set_warnings(planemap-scenes)
install(TARGETS planemap-scenes RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
