// Cold and warm creation of each stage on every Vulkan and OpenCL device, each in a child process forked
// before this process touches a driver (drivers keep process-wide state that a fork cannot share).
//   cold: the child points aquavis's caches (AQUAVIS_CACHE_DIR: the Vulkan pipeline cache, the OpenCL
//         program binaries) and the drivers' own (POCL_CACHE_DIR, MESA_SHADER_CACHE_DIR, NVIDIA's
//         __GL_SHADER_DISK_CACHE_PATH and CUDA_CACHE_PATH) at an empty private folder, opens the device,
//         makes the stage's job and runs its first frame;
//   warm: a second child does the same on the folder the first one filled: a second launch.
// The CPU backend has no caches and is not probed (its rows' setup_ms is its creation).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "aquavis/bench/bench.hpp"

namespace aquavis::bench {

// The probes of the requested stages (those with a setup job) on `backends` (the CPU one is left out), at
// the first requested size. A probe that fails or runs past 10 minutes gives a row with `error` set.
std::vector<SetupRow> probe_setups(const BenchOptions& options, const std::vector<Backend>& backends,
                                   const std::function<void(const std::string&)>& say);

}  // namespace aquavis::bench
