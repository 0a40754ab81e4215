// OpenCL program builds with an on-disk cache of program binaries.
//
// Directory: DeviceOptions::cache_dir (files opencl-*.bin); no disk cache when it is empty.
// Key: a 64-bit FNV-1a hash of the source text, the build options, the device name and the driver
// version. A hit is loaded with clCreateProgramWithBinary; a miss (or a binary the driver rejects) is
// built from source and its CL_PROGRAM_BINARIES saved. Cache read/write failures are logged (the
// target's sink), never fatal.
#pragma once
#include <filesystem>
#include <string>
#include <string_view>

#include "cl_common.hpp"

namespace aquavis::opencl {

struct ProgramTarget {
  cl_context context = nullptr;
  cl_device_id device = nullptr;
  std::string device_name;
  std::string driver_version;
  std::filesystem::path cache_dir;  // empty: no disk cache
  LogSink log;
};

// Builds `source` for the target's device; a build failure throws Error(device) with the build log.
ProgramHandle build_program(const ProgramTarget& target, std::string_view label, std::string_view source,
                            const std::string& options);

}  // namespace aquavis::opencl
