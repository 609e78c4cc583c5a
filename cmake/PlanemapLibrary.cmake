# planemap_add_library(NAME [SHARED] SOURCES ...): the library planemap_NAME, exported as
# planemap::NAME, with its include/ folder public, warnings on, and the library and its
# headers installed into the planemapTargets export set.
function(planemap_add_library name)
  cmake_parse_arguments(ARG "SHARED" "" "SOURCES" ${ARGN})
  set(target planemap_${name})
  if(ARG_SHARED)
    add_library(${target} SHARED ${ARG_SOURCES})
  else()
    add_library(${target} ${ARG_SOURCES})
  endif()
  add_library(planemap::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  planemap_set_warnings(${target})
  install(TARGETS ${target} EXPORT planemapTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
endfunction()
