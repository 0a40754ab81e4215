#include "cl_program_cache.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <system_error>
#include <vector>

namespace aquavis::opencl {
namespace {

template <class... Args>
void say(const LogSink& log, LogLevel level, fmt::format_string<Args...> format, Args&&... args) {
  log(level, fmt::format(format, std::forward<Args>(args)...));
}

constexpr char kMagic[8] = {'A', 'Q', 'V', 'C', 'L', 'B', 'N', '1'};

struct Fnv1a {
  std::uint64_t h = 1469598103934665603ull;
  void add(std::string_view s) {
    for (unsigned char c : s) { h ^= c; h *= 1099511628211ull; }
    // Field separator that includes the length, so that ("ab","c") and ("a","bc") differ.
    const std::uint64_t n = s.size();
    for (int i = 0; i < 8; ++i) { h ^= (n >> (8 * i)) & 0xffu; h *= 1099511628211ull; }
  }
};

std::string hex64(std::uint64_t v) {
  static const char digits[] = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[std::size_t(i)] = digits[v & 0xfu];
  return s;
}

std::string build_log(cl_program program, cl_device_id device) {
  std::size_t size = 0;
  if (clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size) != CL_SUCCESS || size == 0)
    return "(no build log)";
  std::string log(size, '\0');
  if (clGetProgramBuildInfo(program, device, CL_PROGRAM_BUILD_LOG, size, log.data(), nullptr) != CL_SUCCESS)
    return "(no build log)";
  while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
  return log.empty() ? "(empty build log)" : log;
}

// Reads a cached binary; empty when absent or unreadable (logged).
std::vector<unsigned char> read_binary(const std::filesystem::path& file, std::uint64_t key, const LogSink& log) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return {};
  std::ifstream in(file, std::ios::binary);
  char magic[sizeof kMagic];
  std::uint64_t stored_key = 0, size = 0;
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0 ||
      !in.read(reinterpret_cast<char*>(&stored_key), sizeof stored_key) ||
      !in.read(reinterpret_cast<char*>(&size), sizeof size) || stored_key != key || size == 0 || size > (1ull << 31)) {
    say(log, LogLevel::warning, "OpenCL program cache: ignoring unreadable or foreign file {}", file.string());
    return {};
  }
  std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) {
    say(log, LogLevel::warning, "OpenCL program cache: truncated file {}", file.string());
    return {};
  }
  return bytes;
}

void write_binary(const std::filesystem::path& dir, const std::filesystem::path& file, std::uint64_t key,
                  const std::vector<unsigned char>& bytes, const LogSink& log) {
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    say(log, LogLevel::warning, "OpenCL program cache: cannot create {}: {}", dir.string(), ec.message());
    return;
  }
  const auto tmp = file.string() + ".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    const std::uint64_t size = bytes.size();
    out.write(kMagic, sizeof kMagic);
    out.write(reinterpret_cast<const char*>(&key), sizeof key);
    out.write(reinterpret_cast<const char*>(&size), sizeof size);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) {
      say(log, LogLevel::warning, "OpenCL program cache: cannot write {}", tmp);
      std::filesystem::remove(tmp, ec);
      return;
    }
  }
  std::filesystem::rename(tmp, file, ec);  // atomic on POSIX: readers see the old file or the new one
  if (ec) {
    say(log, LogLevel::warning, "OpenCL program cache: cannot rename {} to {}: {}", tmp, file.string(), ec.message());
    std::filesystem::remove(tmp, ec);
  }
}

// clBuildProgram at the build fault-injection point (core/fault_injection.hpp): armed, the build is not
// run and its result is CL_BUILD_PROGRAM_FAILURE. A cached binary's build counts too (a failure there
// falls back to the source, as a rejected binary does).
cl_int build_for_device(cl_program program, cl_device_id device, const std::string& options) {
  if (fault_injection::fails(fault_injection::Point::build)) return CL_BUILD_PROGRAM_FAILURE;
  return clBuildProgram(program, 1, &device, options.c_str(), nullptr, nullptr);
}

std::vector<unsigned char> program_binary(cl_program program) {
  std::size_t size = 0;
  AQV_CL_CHECK(clGetProgramInfo(program, CL_PROGRAM_BINARY_SIZES, sizeof size, &size, nullptr));
  std::vector<unsigned char> bytes(size);
  if (size == 0) return bytes;
  unsigned char* ptr = bytes.data();
  AQV_CL_CHECK(clGetProgramInfo(program, CL_PROGRAM_BINARIES, sizeof ptr, &ptr, nullptr));
  return bytes;
}

}  // namespace

ProgramHandle build_program(const ProgramTarget& target, std::string_view label, std::string_view source,
                            const std::string& options) {
  Fnv1a hash;
  hash.add(source);
  hash.add(options);
  hash.add(target.device_name);
  hash.add(target.driver_version);
  const std::uint64_t key = hash.h;
  const std::filesystem::path& dir = target.cache_dir;
  const auto file = dir.empty() ? std::filesystem::path() : dir / ("opencl-" + std::string(label) + "-" + hex64(key) + ".bin");

  // A hit: the driver's own binary.
  if (!file.empty()) {
    try {
      const auto bytes = read_binary(file, key, target.log);
      if (!bytes.empty()) {
        const unsigned char* ptr = bytes.data();
        const std::size_t size = bytes.size();
        cl_int status = CL_SUCCESS, err = CL_SUCCESS;
        ProgramHandle program(clCreateProgramWithBinary(target.context, 1, &target.device, &size, &ptr, &status, &err));
        if (err == CL_SUCCESS && status != CL_SUCCESS) err = status;
        if (err == CL_SUCCESS) err = build_for_device(program.get(), target.device, options);
        if (err == CL_SUCCESS) {
          say(target.log, LogLevel::debug, "OpenCL program cache: loaded {} from {}", label, file.string());
          return program;
        }
        say(target.log, LogLevel::warning, "OpenCL program cache: the driver rejected {} ({}); rebuilding from source", file.string(),
                     cl_error_name(err));
      }
    } catch (const std::exception& e) {
      say(target.log, LogLevel::warning, "OpenCL program cache: cannot use {}: {}", file.string(), e.what());
    }
  }

  // A miss: build from source.
  const char* text = source.data();
  const std::size_t length = source.size();
  cl_int err = CL_SUCCESS;
  ProgramHandle program(clCreateProgramWithSource(target.context, 1, &text, &length, &err));
  AQV_CL_CHECK_CODE("clCreateProgramWithSource", err);
  const cl_int rc = build_for_device(program.get(), target.device, options);
  if (rc != CL_SUCCESS)
    throw_cl_error("clBuildProgram", rc, __FILE__, __LINE__,
                   "OpenCL program '" + std::string(label) + "' with options '" + options + "', build log:\n" +
                       build_log(program.get(), target.device));
  if (!file.empty()) {
    try {
      const auto bytes = program_binary(program.get());
      if (!bytes.empty()) write_binary(dir, file, key, bytes, target.log);
    } catch (const std::exception& e) {
      say(target.log, LogLevel::warning, "OpenCL program cache: cannot save {}: {}", file.string(), e.what());
    }
  } else {
    say(target.log, LogLevel::debug, "OpenCL program cache: no cache directory (DeviceOptions::cache_dir is empty)");
  }
  return program;
}

}  // namespace aquavis::opencl
