# PLANEMAP_SANITIZE (e.g. "address,undefined"; empty by default): common, the runtime, the
# runtime's YAML adapter and CLI, and every test are compiled and linked with these sanitizers.
# The compiler library, the scenes and the vendored Ipopt stay uninstrumented (their objects
# are those of the normal build, from ccache); every program links the sanitizer runtime
# because planemap_common passes its link options on. scripts/test --sanitize uses it.
set(PLANEMAP_SANITIZE "" CACHE STRING "Sanitizers for common, runtime and the tests, e.g. address,undefined (empty: none)")

function(planemap_sanitize target)
  if(PLANEMAP_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${PLANEMAP_SANITIZE} -fno-omit-frame-pointer -g)
    target_link_options(${target} PUBLIC -fsanitize=${PLANEMAP_SANITIZE})
  endif()
endfunction()
