# Warnings as errors for aquavis's own targets; the reference is compiled without FMA contraction
# so that its floating-point results do not change with the machine or the compiler's mood.
add_library(aquavis_warnings INTERFACE)
add_library(aquavis::warnings ALIAS aquavis_warnings)
target_compile_options(aquavis_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror -ffp-contract=off>)
