#include "cli_common.hpp"

#include <spdlog/spdlog.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "aquavis/error.hpp"
#include "stop_signals.hpp"

namespace aquavis::cli {

void check_output_folder(const std::string& path, const char* option) {
  if (path.empty()) return;
  const std::filesystem::path parent = std::filesystem::absolute(path).parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(parent, ec))
    throw Error(ErrorKind::io, std::string(option) + " " + path + ": cannot write: no folder " + parent.string());
}

void write_text_file(const std::string& path, const std::string& text, const char* option) {
  check_output_folder(path, option);
  const std::filesystem::path target(path);
  const std::string name = std::string(option) + " " + path;
  std::error_code ec;
  // A device or a pipe (/dev/stdout, /dev/full) has no whole file to replace: it is written in place,
  // never renamed over. A file goes to a hidden temporary beside it first.
  const bool in_place = std::filesystem::exists(target, ec) && !std::filesystem::is_regular_file(target, ec);
  const std::filesystem::path file = in_place ? target : target.parent_path() / ("." + target.filename().string() + ".partial");
  auto fail = [&](const std::string& why) {
    if (!in_place) std::filesystem::remove(file, ec);
    return Error(ErrorKind::io, name + ": cannot write" + why);
  };
  const HoldStopSignals whole_file;  // a second Ctrl-C lands after the rename
  {
    errno = 0;
    std::ofstream out(file, in_place ? std::ios::binary : std::ios::binary | std::ios::trunc);
    if (!out.is_open()) throw fail(": cannot create " + file.string() + (errno ? std::string(": ") + std::strerror(errno) : ""));
    out << text;
    out.flush();
    out.close();  // the last bytes may fail only here
    if (!out) throw fail(" (disk full?)");
  }
  if (in_place) return;
  std::filesystem::rename(file, target, ec);
  if (ec) throw fail(": " + ec.message());
}

void DeviceOptions::add_to(CLI::App& app) {
  app.add_option("--backend", backend, "cpu, vulkan or opencl (default: a hardware GPU through Vulkan, then OpenCL, else cpu)")
      ->check(CLI::IsMember({"cpu", "vulkan", "opencl"}));
  app.add_option("--device", index, "device index within the backend (see `aquavis devices`)")->check(CLI::NonNegativeNumber);
}

std::unique_ptr<Device> DeviceOptions::open() const {
  if (backend.empty()) {
    auto choice = open_default_device(aquavis::DeviceOptions::from_environment());
    spdlog::info("device: {}", choice.reason);
    spdlog::info("device: {}", describe(choice.device->info()));
    return std::move(choice.device);
  }
  auto device = open_device(*parse_backend(backend), index, aquavis::DeviceOptions::from_environment());
  spdlog::info("device: {} (requested)", describe(device->info()));
  return device;
}

Progress::Progress(std::optional<int> total, bool enabled) : total_(total), enabled_(enabled) {}

void Progress::tick(std::string_view status) {
  ++count_;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_print_ < std::chrono::milliseconds(200) && !(total_ && count_ == *total_)) return;
  last_print_ = now;
  const double secs = std::chrono::duration<double>(now - start_).count();
  const double fps = secs > 0 ? count_ / secs : 0;
  std::ostringstream line;
  line << "\rframes " << count_;
  if (total_) line << "/" << *total_;
  line.precision(1);
  line << std::fixed << "  " << fps << " fps";
  if (total_ && fps > 0) line << "  ETA " << std::lround((*total_ - count_) / fps) << " s";
  if (!status.empty()) line << "  " << status;
  std::cerr << line.str() << "   " << std::flush;
}

void Progress::done() {
  if (enabled_ && count_ > 0) std::cerr << "\n";
}

std::vector<float> parse_float_list(const std::string& text, const char* option) {
  std::vector<float> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    try {
      std::size_t used = 0;
      const float v = std::stof(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw CLI::ValidationError(option, "'" + item + "' is not a number in '" + text + "'");
    }
  }
  if (out.empty()) throw CLI::ValidationError(option, "needs at least one number");
  return out;
}

}  // namespace aquavis::cli
