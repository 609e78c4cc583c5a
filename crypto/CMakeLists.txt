# planemap::crypto — SHA-256 and Ed25519 signatures, the one target that knows libsodium.
# common links it privately (the content hash, the map signatures), the compiler for the
# input-cloud digests; its header exposes none of libsodium.
find_path(PLANEMAP_SODIUM_INCLUDE_DIR sodium.h)
find_library(PLANEMAP_SODIUM_LIBRARY sodium)
if(NOT PLANEMAP_SODIUM_INCLUDE_DIR OR NOT PLANEMAP_SODIUM_LIBRARY)
  message(FATAL_ERROR "libsodium not found: install libsodium-dev (scripts/setup-deps does)")
endif()

planemap_add_library(crypto SOURCES src/sha256.cpp src/ed25519.cpp)
target_include_directories(planemap_crypto SYSTEM PRIVATE ${PLANEMAP_SODIUM_INCLUDE_DIR})
target_link_libraries(planemap_crypto PRIVATE ${PLANEMAP_SODIUM_LIBRARY})
planemap_sanitize(planemap_crypto)
