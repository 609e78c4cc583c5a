# planemap::runtime — what runs on the robot: locate, search (and, coming, the Ipopt
# trajectory optimisation and the sampler). It links planemap::common and nothing heavier:
# never PCL, CGAL or OpenCV (a test checks its link line).
add_library(planemap_runtime
  src/plan_status.cpp
  src/locate.cpp
  src/graph_search.cpp)
add_library(planemap::runtime ALIAS planemap_runtime)
set_target_properties(planemap_runtime PROPERTIES EXPORT_NAME runtime OUTPUT_NAME planemap_runtime)
target_include_directories(planemap_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(planemap_runtime PUBLIC planemap::common)
planemap_set_warnings(planemap_runtime)

install(TARGETS planemap_runtime EXPORT planemapTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
