# Warnings are set per target, never through global flags.
function(planemap_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                         -Wnon-virtual-dtor -Wold-style-cast -Wno-unused-parameter)
endfunction()
