# planemap::common — the map model, map-file I/O and small geometry. Eigen and HDF5, and
# planemap::crypto (privately) for the content hash and the map signatures: libsodium stays
# inside that target (docs/architecture.md).
file(READ "${PLANEMAP_SCHEMA_DIR}/pmap_v1.layout" PLANEMAP_LAYOUT_TEXT)
configure_file(src/map_layout_text.cpp.in "${CMAKE_CURRENT_BINARY_DIR}/map_layout_text.cpp" @ONLY)
configure_file(include/planemap/version.hpp.in "${CMAKE_CURRENT_BINARY_DIR}/include/planemap/version.hpp" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PLANEMAP_SCHEMA_DIR}/pmap_v1.layout")

planemap_add_library(common SOURCES
  src/status.cpp
  src/map.cpp
  src/map_layout.cpp
  src/map_io.cpp
  src/map_read.cpp
  src/map_hdf5.cpp
  src/map_validate.cpp
  src/map_hash.cpp
  src/map_signature.cpp
  src/map_bytes.cpp
  src/geometry.cpp
  src/map_explain.cpp
  src/map_diff.cpp
  src/grid_search.cpp
  "${CMAKE_CURRENT_BINARY_DIR}/map_layout_text.cpp")
target_include_directories(planemap_common PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
target_link_libraries(planemap_common PUBLIC Eigen3::Eigen PRIVATE hdf5::hdf5_cpp hdf5::hdf5 planemap::crypto)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/include/planemap/version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/planemap)
planemap_sanitize(planemap_common)
