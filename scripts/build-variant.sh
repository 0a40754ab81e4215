#!/usr/bin/env bash
# Configures, builds and tests one reduced configuration of aquavis in its own folder, build-<variant>,
# beside the full build in ./build. CI runs `cpu-only` after the full suite (.ci/run).
#   cpu-only    -DAQUAVIS_WITH_VULKAN=OFF -DAQUAVIS_WITH_OPENCL=OFF -DAQUAVIS_WITH_DNN=OFF
#   no-vulkan   -DAQUAVIS_WITH_VULKAN=OFF
#   no-opencl   -DAQUAVIS_WITH_OPENCL=OFF
#   no-videoio  -DAQUAVIS_WITH_VIDEOIO=OFF
# Runs every test but the data-backed ones (label data). AQUAVIS_REQUIRE_BACKENDS (default: cpu) names
# the backends that must have a device; one the variant does not build fails, as it should.
# Extra arguments go to ctest (e.g. -L parity). Uses ccache when installed, as scripts/build.sh does, so
# the sources a variant shares with the full build are not compiled twice.
set -euo pipefail
cd "$(dirname "$0")/.."
variant=${1:?usage: scripts/build-variant.sh cpu-only|no-vulkan|no-opencl|no-videoio [ctest arguments]}
shift
case "$variant" in
  cpu-only) options=(-DAQUAVIS_WITH_VULKAN=OFF -DAQUAVIS_WITH_OPENCL=OFF -DAQUAVIS_WITH_DNN=OFF) ;;
  no-vulkan) options=(-DAQUAVIS_WITH_VULKAN=OFF) ;;
  no-opencl) options=(-DAQUAVIS_WITH_OPENCL=OFF) ;;
  no-videoio) options=(-DAQUAVIS_WITH_VIDEOIO=OFF) ;;
  *) echo "build-variant.sh: unknown variant '$variant' (cpu-only, no-vulkan, no-opencl, no-videoio)" >&2; exit 2 ;;
esac
dir=build-$variant
launcher=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$PWD}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" "${options[@]}"
cmake --build "$dir"
echo "== $variant: devices the tests run on =="
"./$dir/aquavis" devices
export AQUAVIS_REQUIRE_BACKENDS=${AQUAVIS_REQUIRE_BACKENDS:-cpu}
echo "== $variant: ctest (AQUAVIS_REQUIRE_BACKENDS=$AQUAVIS_REQUIRE_BACKENDS; data-backed tests left out) =="
ctest --test-dir "$dir" --output-on-failure -j "$(nproc)" -LE '^data$' "$@"
