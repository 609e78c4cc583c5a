# planemap::runtime — what runs on the robot: locate, search (and, coming, the Ipopt
# trajectory optimisation and the sampler). It links planemap::common and nothing heavier:
# never PCL, CGAL or OpenCV (a test checks its link line).
planemap_add_library(runtime SOURCES
  src/plan_status.cpp
  src/locate.cpp
  src/graph_search.cpp)
target_link_libraries(planemap_runtime PUBLIC planemap::common)
