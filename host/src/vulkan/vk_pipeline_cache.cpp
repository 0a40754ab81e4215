// The on-disk VkPipelineCache: one file per device model and driver build, so that a driver update or
// another GPU never sees a foreign cache. Folder: DeviceOptions::cache_dir (none when empty). Problems are
// logged, never thrown: the cache only saves compile time.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include <unistd.h>

#include "vk_device.hpp"

namespace aquavis::vk {
std::string pipeline_cache_file(const std::string& cache_dir, const VkPhysicalDeviceProperties& p) {
  if (cache_dir.empty()) return {};
  const std::filesystem::path dir(cache_dir);
  char name[128];
  int n = std::snprintf(name, sizeof name, "vulkan_pipelines_%04x_%04x_", p.vendorID, p.deviceID);
  for (std::uint8_t b : p.pipelineCacheUUID) n += std::snprintf(name + n, sizeof name - std::size_t(n), "%02x", b);
  std::snprintf(name + n, sizeof name - std::size_t(n), ".bin");
  return (dir / name).string();
}

std::vector<std::uint8_t> load_pipeline_cache(const std::string& path, const VkPhysicalDeviceProperties& p,
                                              const Instance& instance) {
  if (path.empty()) return {};
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return {};
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) {
    instance.log_problem("cannot read the pipeline cache " + path + "; starting with an empty cache");
    return {};
  }
  // The header (VkPipelineCacheHeaderVersionOne) must name this very device and driver build; drivers
  // should reject foreign data themselves, but not every driver is careful.
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, data.data() + at, 4);
    return v;
  };
  if (data.size() < 32 || u32(0) < 32 || u32(4) != VK_PIPELINE_CACHE_HEADER_VERSION_ONE || u32(8) != p.vendorID ||
      u32(12) != p.deviceID || std::memcmp(data.data() + 16, p.pipelineCacheUUID, VK_UUID_SIZE) != 0) {
    instance.log_problem("ignoring the pipeline cache " + path + ": it is not from this device and driver");
    return {};
  }
  return data;
}

void save_pipeline_cache(const std::string& path, const std::vector<std::uint8_t>& data, const Instance& instance) {
  if (path.empty() || data.empty()) return;
  try {
    const std::filesystem::path target(path);
    std::filesystem::create_directories(target.parent_path());
    // Write a private temporary file, then rename: readers never see half a cache.
    const std::filesystem::path tmp = target.string() + ".tmp" + std::to_string(::getpid());
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out.write(reinterpret_cast<const char*>(data.data()), std::streamsize(data.size()));
      if (!out) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw std::runtime_error("cannot write " + tmp.string());
      }
    }
    std::error_code ec;
    std::filesystem::rename(tmp, target, ec);
    if (ec) {
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot rename the temporary file");
    }
  } catch (const std::exception& e) {
    instance.log_problem("cannot save the pipeline cache " + path + ": " + e.what());
  }
}

}  // namespace aquavis::vk
