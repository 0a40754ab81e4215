#!/usr/bin/env bash
# Installs the Debian 12 packages aquavis needs, only those missing (idempotent). Uses sudo when not root.
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config git ccache
  libvulkan-dev vulkan-validationlayers glslang-tools spirv-tools mesa-vulkan-drivers vulkan-tools
  ocl-icd-opencl-dev opencl-headers pocl-opencl-icd clinfo
  libopencv-dev libopencv-contrib-dev libeigen3-dev
  libgtest-dev libgmock-dev python3-onnx protobuf-compiler libprotobuf-dev
  ffmpeg  # the live-stream loss test serves an MJPEG stream on 127.0.0.1 with it (tests/cli/live_stream_test.cpp)
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libtbb-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
