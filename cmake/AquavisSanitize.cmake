# AQUAVIS_SANITIZE: build every target of the tree with sanitizers, for the checks CI runs (docs/reliability.md).
#   -DAQUAVIS_SANITIZE=address,undefined   AddressSanitizer + LeakSanitizer + UndefinedBehaviorSanitizer
#   -DAQUAVIS_SANITIZE=thread              ThreadSanitizer (cannot be combined with address)
# A finding stops the program (no recovery), so a test with a finding fails. The run-time options and the
# suppression files for findings inside drivers are in tests/sanitizers/ (scripts/sanitize.sh sets them).
set(AQUAVIS_SANITIZE "" CACHE STRING "Sanitizers for every target: '', 'address,undefined' or 'thread'")
if(AQUAVIS_SANITIZE STREQUAL "")
  return()
endif()
if(NOT AQUAVIS_SANITIZE MATCHES "^(address|undefined|address,undefined|undefined,address|thread)$")
  message(FATAL_ERROR "AQUAVIS_SANITIZE='${AQUAVIS_SANITIZE}': use 'address,undefined', 'address', 'undefined' or 'thread'")
endif()
# -O1 -g1 after the build type's flags: the optimisation the sanitizers' manuals advise, line tables for
# the reports' file:line, and about half the compile time of -O2 -g on the 2-core CI machine.
set(aquavis_sanitize_flags -fsanitize=${AQUAVIS_SANITIZE} -fno-omit-frame-pointer -O1 -g1)
if(AQUAVIS_SANITIZE MATCHES "undefined")
  # float-divide-by-zero is defined in IEEE 754 and used on purpose nowhere; checking it costs nothing.
  list(APPEND aquavis_sanitize_flags -fno-sanitize-recover=all -fsanitize=float-divide-by-zero)
endif()
add_compile_options(${aquavis_sanitize_flags})
add_link_options(-fsanitize=${AQUAVIS_SANITIZE})
# GCC 12 with sanitizers warns -Wmaybe-uninitialized inside libstdc++'s <regex> (included by
# host/src/eval/otb.cpp): a false positive the instrumentation causes (GCC's manual says sanitizers may
# add warnings). Still a warning here, not an error, so the sanitized tree builds with -Werror.
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-error=maybe-uninitialized>)
message(STATUS "aquavis: sanitizers on every target: ${AQUAVIS_SANITIZE}")
