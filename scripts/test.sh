#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, lists the devices the tests will use, runs ctest.
# Set AQUAVIS_REQUIRE_BACKENDS=cpu,vulkan,opencl to make a missing backend a failure (CI does).
# Set AQUAVIS_DATA to the shared data folder to run the tests on real images too.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
echo "== devices the tests run on =="
./build/aquavis devices
ctest --test-dir build --output-on-failure -j "$(nproc)"
