# libFuzzer targets (PLANEMAP_FUZZ=ON, clang only; off by default so the normal build and CI
# are unaffected). scripts/fuzz configures build-fuzz/ with clang-14 and runs one target.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PLANEMAP_FUZZ needs clang (libFuzzer): configure with CXX=clang++-14")
endif()
# The library under test instrumented for coverage and ASan/UBSan; HDF5 itself is the
# system's, uninstrumented (ASan still sees its memcpy/memset into our buffers).
target_compile_options(planemap_common PRIVATE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
target_link_options(planemap_common PUBLIC -fsanitize=address,undefined)

add_executable(fuzz_map_loader fuzz_map_loader.cpp)
target_link_libraries(fuzz_map_loader PRIVATE planemap::common hdf5::hdf5)
target_compile_options(fuzz_map_loader PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_map_loader PRIVATE -fsanitize=fuzzer,address,undefined)
planemap_set_warnings(fuzz_map_loader)

# Writes the seed corpus: small valid maps written by writeMap.
add_executable(fuzz_write_seeds write_seeds.cpp)
target_link_libraries(fuzz_write_seeds PRIVATE planemap::common)
planemap_set_warnings(fuzz_write_seeds)

# The cloud readers, compiled from the compiler's sources (they need neither PCL nor CGAL).
add_executable(fuzz_cloud_reader fuzz_cloud_reader.cpp ${PROJECT_SOURCE_DIR}/compiler/src/cloud_io.cpp
               ${PROJECT_SOURCE_DIR}/compiler/src/sha256.cpp)
target_include_directories(fuzz_cloud_reader PRIVATE ${PROJECT_SOURCE_DIR}/compiler/include)
target_link_libraries(fuzz_cloud_reader PRIVATE planemap::common planemap::crypto)
target_compile_options(fuzz_cloud_reader PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_cloud_reader PRIVATE -fsanitize=fuzzer,address,undefined)
planemap_set_warnings(fuzz_cloud_reader)

# The YAML config adapters of planemapc and planemap-plan, compiled from their sources (with
# the planner config's validation; neither PCL, CGAL nor Ipopt is needed). yaml-cpp is the
# system's, uninstrumented.
find_package(yaml-cpp REQUIRED)
add_executable(fuzz_config_yaml fuzz_config_yaml.cpp ${PROJECT_SOURCE_DIR}/compiler/src/config_yaml.cpp
               ${PROJECT_SOURCE_DIR}/compiler/src/gravity.cpp
               ${PROJECT_SOURCE_DIR}/runtime/tools/planner_config_yaml.cpp
               ${PROJECT_SOURCE_DIR}/runtime/src/planner_config.cpp)
target_include_directories(fuzz_config_yaml PRIVATE ${PROJECT_SOURCE_DIR}/compiler/include
                           ${PROJECT_SOURCE_DIR}/runtime/include ${PROJECT_SOURCE_DIR}/runtime/tools)
target_link_libraries(fuzz_config_yaml PRIVATE planemap::common yaml-cpp)
target_compile_options(fuzz_config_yaml PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_config_yaml PRIVATE -fsanitize=fuzzer,address,undefined)
planemap_set_warnings(fuzz_config_yaml)

# planemapc batch's manifest and summary readers, compiled from their sources (yaml-cpp and
# nlohmann-json the system's, uninstrumented).
find_package(nlohmann_json 3 REQUIRED)
add_executable(fuzz_batch_inputs fuzz_batch_inputs.cpp ${PROJECT_SOURCE_DIR}/compiler/src/batch_manifest.cpp
               ${PROJECT_SOURCE_DIR}/compiler/src/batch_summary.cpp)
target_include_directories(fuzz_batch_inputs PRIVATE ${PROJECT_SOURCE_DIR}/compiler/src ${PROJECT_SOURCE_DIR}/compiler/include)
target_link_libraries(fuzz_batch_inputs PRIVATE planemap::common yaml-cpp nlohmann_json::nlohmann_json)
target_compile_options(fuzz_batch_inputs PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
target_link_options(fuzz_batch_inputs PRIVATE -fsanitize=fuzzer,address,undefined)
planemap_set_warnings(fuzz_batch_inputs)
