# AQUAVIS_FUZZ: a build of libFuzzer targets (fuzz/), one per parser of outside input (docs/reliability.md,
# "Fuzzing"). Every target of the tree is compiled with ASan + UBSan and libFuzzer's coverage
# instrumentation, so that a finding inside aquavis's own code is caught, not only one in the harness.
# Needs Clang (Debian 12: clang-14 and libclang-rt-14-dev). fuzz/run.sh configures and runs it.
# Without it, a normal build with tests replays the committed corpora as ctest tests (label fuzz).
option(AQUAVIS_FUZZ "Build the libFuzzer targets in fuzz/ (Clang only; instruments every target)" OFF)
if(NOT AQUAVIS_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "AQUAVIS_FUZZ=ON needs Clang's libFuzzer, and the C++ compiler is ${CMAKE_CXX_COMPILER_ID}: configure a fresh "
                      "build folder with -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 (Debian: clang-14, libclang-rt-14-dev)")
endif()
if(NOT AQUAVIS_SANITIZE STREQUAL "")
  message(FATAL_ERROR "AQUAVIS_FUZZ=ON brings its own sanitizers (address,undefined): leave AQUAVIS_SANITIZE empty")
endif()
# fuzzer-no-link: coverage feedback from the library too; the targets add -fsanitize=fuzzer (its main()).
# -fno-sanitize-recover: a UB report stops the run, so libFuzzer saves the input as a crash.
add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=all -fsanitize=float-divide-by-zero
                    -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=address,undefined)
message(STATUS "aquavis: fuzz build (libFuzzer, ASan, UBSan on every target)")
