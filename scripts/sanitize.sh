#!/usr/bin/env bash
# Builds aquavis with sanitizers and runs the tests under them (CI runs both, .ci/run; docs/reliability.md).
#   scripts/sanitize.sh address   ASan + LeakSanitizer + UBSan in build-asan: the unit, parity, device, CLI,
#                                 package and fuzz-corpus tests (not the data-backed ones)
#   scripts/sanitize.sh thread    TSan in build-tsan: the concurrency tests (two pipelines and two trackers
#                                 on one device from two threads) on lavapipe and PoCL
# Any finding fails its test. Findings inside the Mesa and PoCL drivers and the libraries under them are
# suppressed by tests/sanitizers/*.supp, one commented entry per finding; nothing of aquavis's is.
# Extra arguments go to ctest. Uses ccache when installed, as scripts/build.sh does.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:?usage: scripts/sanitize.sh address|thread [ctest arguments]}
shift
supp=$PWD/tests/sanitizers
launcher=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# Fewer concurrent runs than the plain build's 10: the instrumented code is 3-15x slower.
export AQUAVIS_CONCURRENCY_RUNS=${AQUAVIS_CONCURRENCY_RUNS:-3}
case "$kind" in
  address)
    dir=build-asan
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" -DAQUAVIS_SANITIZE=address,undefined
    cmake --build "$dir"
    export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:strict_string_checks=1:check_initialization_order=1
    export LSAN_OPTIONS=suppressions=$supp/lsan.supp:print_suppressions=0
    export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp
    labels='^data$'
    ;;
  thread)
    dir=build-tsan
    cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" -DAQUAVIS_SANITIZE=thread
    cmake --build "$dir" --target concurrency_test
    export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp:print_suppressions=0
    labels='^data$'
    # lavapipe and PoCL only: Debian's oneTBB is not instrumented, so on the CPU backend every handoff of
    # a task to a worker reads as a race (docs/reliability.md, "Sanitizers").
    set -- -R '^AllDevices/Concurrency\..*/(vulkan|opencl)' "$@"
    ;;
  *) echo "sanitize.sh: unknown sanitizer '$kind' (address, thread)" >&2; exit 2 ;;
esac
echo "== $kind sanitizers: devices the tests run on =="
if [ -x "$dir/aquavis" ]; then "./$dir/aquavis" devices; fi
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" -LE "$labels" "$@"
