// What machine the numbers come from: /proc/cpuinfo, /proc/meminfo, /etc/os-release, the kernel, the
// compiler, OpenCV, the aquavis commit (aquavis_commit.hpp, written at build time by
// cmake/AquavisCommit.cmake: the HEAD commit, "-dirty" when tracked files differ), and the devices.
#include <sys/utsname.h>

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <opencv2/core/version.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "aquavis/bench/bench.hpp"
#include "aquavis_commit.hpp"

namespace aquavis::bench {
namespace {

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// The value of the first "key : value" line whose key is one of `keys`, in the order given.
std::string cpuinfo_field(std::initializer_list<const char*> keys) {
  for (const char* key : keys) {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);) {
      const auto colon = line.find(':');
      if (colon == std::string::npos || trim(line.substr(0, colon)) != key) continue;
      if (auto v = trim(line.substr(colon + 1)); !v.empty()) return v;
    }
  }
  return {};
}

std::uint64_t mem_total_bytes() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("MemTotal:", 0) == 0) {
      std::istringstream s(line.substr(9));
      std::uint64_t kib = 0;
      s >> kib;
      return kib * 1024;
    }
  return 0;
}

std::string os_name() {
  std::ifstream in("/etc/os-release");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("PRETTY_NAME=", 0) == 0) {
      std::string v = trim(line.substr(12));
      if (v.size() >= 2 && (v.front() == '"' || v.front() == '\'') && v.back() == v.front()) v = v.substr(1, v.size() - 2);
      if (!v.empty()) return v;
    }
  utsname u{};
  if (uname(&u) == 0) return u.sysname;
  return "unknown";
}

std::string kernel_release() {
  utsname u{};
  if (uname(&u) == 0) return std::string(u.release) + " " + u.machine;
  return "unknown";
}

std::string compiler_name() {
#if defined(__clang__)
  return __VERSION__;  // "Debian Clang 14.0.6" and the like
#elif defined(__GNUC__)
  return std::string("GCC ") + __VERSION__;
#else
  return __VERSION__;
#endif
}

// The variables that steer the runtimes and drivers whose speed is measured.
std::vector<std::pair<std::string, std::string>> relevant_environment() {
  static const char* const prefixes[] = {"OMP_",  "GOMP_", "KMP_",  "OPENCV_", "POCL_",    "VK_",
                                         "LP_",   "MESA_", "GALLIUM_", "AQUAVIS_", "CUDA_", "__GL_"};
  std::vector<std::pair<std::string, std::string>> out;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry(*e);
    const auto eq = entry.find('=');
    if (eq == std::string::npos) continue;
    const std::string name = entry.substr(0, eq);
    for (const char* p : prefixes)
      if (name.rfind(p, 0) == 0) {
        out.emplace_back(name, entry.substr(eq + 1));
        break;
      }
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

double load_average() {
  std::ifstream in("/proc/loadavg");
  double one = -1;
  if (!(in >> one)) return -1;
  return one;
}

MachineInfo describe_machine() {
  MachineInfo m;
  m.cpu_model = cpuinfo_field({"model name", "Model", "Hardware", "cpu model", "Processor"});
  if (m.cpu_model.empty()) m.cpu_model = "unknown";
  m.cores = int(std::thread::hardware_concurrency());
  m.memory_bytes = mem_total_bytes();
  m.os = os_name();
  m.kernel = kernel_release();
  m.compiler = compiler_name();
  m.opencv_version = CV_VERSION;
  m.aquavis_commit = AQUAVIS_GIT_COMMIT;
  m.environment = relevant_environment();
  try {
    m.devices = enumerate_devices(nullptr);
  } catch (const std::exception&) {
    // enumerate_devices already turns backend failures into problems; anything else leaves the list empty.
  }
  return m;
}

}  // namespace aquavis::bench
