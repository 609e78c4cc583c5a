# planemap::common — the map model, map-file I/O and small geometry. Eigen and HDF5 only.
file(READ "${PLANEMAP_SCHEMA_DIR}/pmap_v1.layout" PLANEMAP_LAYOUT_TEXT)
configure_file(src/map_layout_text.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/map_layout_text.cpp" @ONLY)
configure_file(include/planemap/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/include/planemap/version.hpp" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PLANEMAP_SCHEMA_DIR}/pmap_v1.layout")

add_library(planemap_common
  src/status.cpp
  src/map.cpp
  src/map_layout.cpp
  src/map_io.cpp
  src/geometry.cpp
  src/grid_search.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/map_layout_text.cpp")
add_library(planemap::common ALIAS planemap_common)
set_target_properties(planemap_common PROPERTIES EXPORT_NAME common OUTPUT_NAME planemap_common)
target_include_directories(planemap_common PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(planemap_common PUBLIC Eigen3::Eigen PRIVATE hdf5::hdf5_cpp hdf5::hdf5)
planemap_set_warnings(planemap_common)

install(TARGETS planemap_common EXPORT planemapTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/planemap/version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/planemap)
