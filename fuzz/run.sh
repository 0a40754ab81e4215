#!/usr/bin/env bash
# Runs the fuzz targets (docs/reliability.md, "Fuzzing"), one after the other:
#   fuzz/run.sh [SECONDS | -runs=N] [TARGET...]     default: 60 seconds each, every target
# Configures and builds the fuzz build (build-fuzz/, clang-14, -DAQUAVIS_FUZZ=ON) when needed. Each
# target starts from its committed seeds (fuzz/corpus/TARGET) and grows its own corpus in
# build-fuzz/corpus/TARGET, kept between runs; a crash, sanitizer report, leak, timeout or
# out-of-memory input is written to build-fuzz/findings/TARGET/ and stops that target. Prints one line
# per target: executions, seconds, corpus files, findings. Exits 1 when any target has a finding.
# Environment: BUILD (build folder, default build-fuzz), JOBS (build jobs, default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD:-build-fuzz}
budget=${1:-60}
shift || true
if [[ $budget == -runs=* ]]; then limit=("$budget"); else limit=(-max_total_time="$budget"); fi

all=(config_yaml config_set groundtruth init_box board_text image_decode cdnet_sequence json_names stereo_rig onnx_model)
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=("${all[@]}")

if [[ ! -f $build/CMakeCache.txt ]]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAQUAVIS_FUZZ=ON \
    -DAQUAVIS_WITH_VULKAN=OFF -DAQUAVIS_WITH_OPENCL=OFF -DAQUAVIS_WITH_DNN=OFF -DAQUAVIS_BUILD_TESTS=OFF \
    -DAQUAVIS_BUILD_EXAMPLES=OFF $(command -v ccache >/dev/null && echo -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
nice ninja -C "$build" -j"${JOBS:-2}" "${targets[@]/#/fuzz_}"

# The same decoder limit as the corpus replays (fuzz/CMakeLists.txt: AQUAVIS_FUZZ_ENV).
export OPENCV_IO_MAX_IMAGE_PIXELS=65536
# No allocation stacks and a 16 MiB quarantine: about twice the executions for the allocation-heavy
# targets (JSON, YAML). A finding still stops the run; replay its file for the full report.
export ASAN_OPTIONS=${ASAN_OPTIONS:-malloc_context_size=0:quarantine_size_mb=16}
status=0
printf '%-16s %12s %8s %8s %8s\n' target executions seconds corpus findings
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t findings=$build/findings/$t log=$build/findings/$t.log
  mkdir -p "$corpus" "$findings"
  start=$(date +%s)
  # -max_len 4096: the configuration dump (14 KiB) is a seed, but short inputs fuzz faster.
  nice "$build/fuzz/fuzz_$t" "${limit[@]}" -max_len=4096 -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$corpus" "fuzz/corpus/$t" >"$log" 2>&1 || status=1
  seconds=$(($(date +%s) - start))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  printf '%-16s %12s %8s %8s %8s\n' "$t" "${execs:-?}" "$seconds" "$(find "$corpus" -type f | wc -l)" \
    "$(find "$findings" -type f | wc -l)"
done
[[ $status -eq 0 ]] || echo "findings: see $build/findings/ (the log of each target: $build/findings/TARGET.log)"
exit $status
