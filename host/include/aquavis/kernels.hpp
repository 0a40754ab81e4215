// Kernels embedded in the binary at build time (see cmake/AquavisEmbed.cmake).
#pragma once
#include <cstdint>
#include <span>
#include <string_view>

namespace aquavis::kernels {
// Validated SPIR-V of kernels/vulkan/<name>.comp; empty if there is no such kernel.
std::span<const std::uint32_t> spirv(std::string_view name);
// OpenCL C source of kernels/opencl/<name>.cl with its kernels/common includes resolved; empty if none.
std::string_view opencl_source(std::string_view name);
}  // namespace aquavis::kernels
