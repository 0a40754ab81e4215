# aquavis::warnings: warnings as errors for aquavis's own targets (a style rule, not part of any result).
add_library(aquavis_warnings INTERFACE)
add_library(aquavis::warnings ALIAS aquavis_warnings)
target_compile_options(aquavis_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror>)

# aquavis::numerics: the numerics contract (docs/numerics.md). No FMA contraction, so that float code
# gives the same bits on every machine and compiler (x86-64 without FMA, aarch64 where GCC would
# otherwise fuse a*b+c). Linked by every target whose float results must match the reference bit for
# bit or are pinned by tests: the reference, the device layer (the CPU backend computes on the host;
# the GPU backends' host code computes the floats it hands the kernels), the trackers and pipeline, the synthetic
# scene (its frames are pinned by hash), and the tests that compute expected values.
add_library(aquavis_numerics INTERFACE)
add_library(aquavis::numerics ALIAS aquavis_numerics)
target_compile_options(aquavis_numerics INTERFACE $<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>)
