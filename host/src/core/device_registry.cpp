#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <string>

#include <spdlog/spdlog.h>

#include "aquavis/error.hpp"
#include "../cpu/cpu_threads.hpp"
#include "backends.hpp"

namespace aquavis {

std::string_view to_string(Backend b) {
  switch (b) {
    case Backend::cpu: return "cpu";
    case Backend::vulkan: return "vulkan";
    case Backend::opencl: return "opencl";
  }
  return "unknown";
}

std::optional<Backend> parse_backend(std::string_view name) {
  for (Backend b : {Backend::cpu, Backend::vulkan, Backend::opencl})
    if (to_string(b) == name) return b;
  return std::nullopt;
}

std::vector<DeviceInfo> enumerate_devices(Backend backend, const DeviceOptions& options) {
  switch (backend) {
    case Backend::cpu: return cpu_devices(options);
#if AQUAVIS_HAS_VULKAN
    case Backend::vulkan: return vulkan_devices();
#else
    case Backend::vulkan: throw Error(ErrorKind::backend_unavailable, "aquavis was built without Vulkan (AQUAVIS_WITH_VULKAN=OFF)");
#endif
#if AQUAVIS_HAS_OPENCL
    case Backend::opencl: return opencl_devices();
#else
    case Backend::opencl: throw Error(ErrorKind::backend_unavailable, "aquavis was built without OpenCL (AQUAVIS_WITH_OPENCL=OFF)");
#endif
  }
  return {};
}

std::vector<DeviceInfo> enumerate_devices(std::vector<std::string>* problems, const DeviceOptions& options) {
  std::vector<DeviceInfo> all;
  for (Backend b : {Backend::cpu, Backend::vulkan, Backend::opencl}) {
    try {
      auto list = enumerate_devices(b, options);
      if (list.empty() && problems) problems->push_back(std::string(to_string(b)) + ": no devices found");
      all.insert(all.end(), list.begin(), list.end());
    } catch (const Error& e) {
      if (problems) problems->push_back(std::string(to_string(b)) + ": " + e.what());
    }
  }
  return all;
}

std::unique_ptr<Device> open_device(Backend backend, int index, const DeviceOptions& options) {
  std::vector<DeviceInfo> list;
  try {
    list = enumerate_devices(backend, options);
  } catch (const Error& e) {
    throw Error(ErrorKind::backend_unavailable,
                "backend '" + std::string(to_string(backend)) + "' has no device " + std::to_string(index) + ": " + e.what());
  }
  if (index < 0 || index >= int(list.size())) {
    std::ostringstream m;
    m << "backend '" << to_string(backend) << "' has no device " << index << " (" << list.size() << " found";
    if (backend == Backend::vulkan) m << "; is mesa-vulkan-drivers or a GPU driver installed?";
    if (backend == Backend::opencl) m << "; is pocl-opencl-icd or a GPU OpenCL driver installed?";
    m << ")";
    throw Error(ErrorKind::backend_unavailable, m.str());
  }
  switch (backend) {
    case Backend::cpu: return open_cpu_device(index, options);
#if AQUAVIS_HAS_VULKAN
    case Backend::vulkan: return open_vulkan_device(index, options);
#else
    case Backend::vulkan: break;  // not built: enumerate_devices threw above
#endif
#if AQUAVIS_HAS_OPENCL
    case Backend::opencl: return open_opencl_device(index, options);
#else
    case Backend::opencl: break;  // not built: enumerate_devices threw above
#endif
  }
  throw Error(ErrorKind::backend_unavailable, "unknown backend");
}

DefaultDevice open_default_device(const DeviceOptions& options) {
  std::vector<std::string> problems;
  for (Backend b : {Backend::vulkan, Backend::opencl}) {
    std::vector<DeviceInfo> list;
    try {
      list = enumerate_devices(b, options);
    } catch (const Error& e) {
      problems.push_back(std::string(to_string(b)) + ": " + e.what());
      continue;
    }
    for (const auto& info : list)
      if (info.gpu && !info.software)
        return {open_device(b, info.index, options), "took the hardware GPU '" + info.name + "' through " + std::string(to_string(b)) +
                                                " (device " + std::to_string(info.index) + ")"};
  }
  std::string why = "no hardware GPU found through Vulkan or OpenCL; took the CPU backend";
  for (const auto& p : problems) why += " [" + p + "]";
  return {open_device(Backend::cpu, 0, options), why};
}

void log_to_spdlog(LogLevel level, std::string_view message) {
  switch (level) {
    case LogLevel::debug: spdlog::debug("{}", message); break;
    case LogLevel::info: spdlog::info("{}", message); break;
    case LogLevel::warning: spdlog::warn("{}", message); break;
    case LogLevel::error: spdlog::error("{}", message); break;
  }
}

namespace {
// "1048576", "512K", "64M", "2G" (powers of 1024); throws Error(invalid_argument) naming `what`.
std::uint64_t parse_byte_count(const char* what, const std::string& text) {
  std::size_t used = 0;
  unsigned long long n = 0;
  try {
    n = std::stoull(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const std::string suffix = text.substr(std::min(used, text.size()));
  const int shift = suffix.empty() ? 0 : suffix == "K" || suffix == "k" ? 10 : suffix == "M" || suffix == "m" ? 20 : suffix == "G" || suffix == "g" ? 30 : -1;
  if (used == 0 || n == 0 || shift < 0 || text[0] == '-' || n > (~0ull >> shift))
    throw Error(ErrorKind::invalid_argument, std::string(what) + "='" + text + "': expected a positive byte count (e.g. 1073741824, 512M, 2G)");
  return std::uint64_t(n) << shift;
}
}  // namespace

DeviceOptions DeviceOptions::from_environment() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v ? std::string(v) : std::string();
  };
  DeviceOptions o;
  o.cpu_threads = cpu::thread_count_from(std::getenv("OMP_NUM_THREADS"), 0);
  o.vulkan_validation = env("AQUAVIS_VULKAN_VALIDATION") == "1";
  if (const std::string d = env("AQUAVIS_CACHE_DIR"); !d.empty()) o.cache_dir = d;
  else if (const std::string x = env("XDG_CACHE_HOME"); !x.empty()) o.cache_dir = x + "/aquavis";
  else if (const std::string h = env("HOME"); !h.empty()) o.cache_dir = h + "/.cache/aquavis";
  o.opencl_tuning = env("AQUAVIS_OPENCL_TUNING");
  if (const std::string m = env("AQUAVIS_CPU_MEMORY_LIMIT"); !m.empty()) o.cpu_memory_limit = parse_byte_count("AQUAVIS_CPU_MEMORY_LIMIT", m);
  return o;
}

std::string describe(const DeviceInfo& d) {
  std::ostringstream s;
  s << to_string(d.backend) << ":" << d.index << "  " << d.name << "  ["
    << (d.software ? "software" : (d.gpu ? "hardware GPU" : "hardware")) << "]";
  if (!d.api_version.empty()) s << "  api " << d.api_version;
  if (!d.driver.empty()) s << "  driver " << d.driver;
  if (d.compute_units) s << "  units " << d.compute_units;
  if (d.max_workgroup_size) s << "  max workgroup " << d.max_workgroup_size;
  if (d.subgroup_size) s << "  subgroup " << d.subgroup_size;
  if (d.memory_bytes) s << "  memory " << (d.memory_bytes >> 20) << " MiB";
  if (d.max_allocation_bytes) s << "  max alloc " << (d.max_allocation_bytes >> 20) << " MiB";
  return s.str();
}

}  // namespace aquavis
