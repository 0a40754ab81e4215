// Setup probes in forked children (see setup_probe.hpp). A child reports one JSON array on a pipe: per
// device of the backend {index, name, software, open_ms, setup_ms} or {error}.
#include "setup_probe.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "aquavis/error.hpp"
#include "measure.hpp"
#include "stages.hpp"

namespace aquavis::bench {
namespace {

namespace fs = std::filesystem;
constexpr int kChildSeconds = 600;

// Every cache a device open or a kernel build may read, pointed into `dir`.
void point_caches_at(const fs::path& dir) {
  const std::pair<const char*, const char*> caches[] = {
      {"AQUAVIS_CACHE_DIR", "aquavis"},         {"POCL_CACHE_DIR", "pocl"},
      {"MESA_SHADER_CACHE_DIR", "mesa"},        {"__GL_SHADER_DISK_CACHE_PATH", "nvidia-gl"},
      {"CUDA_CACHE_PATH", "nvidia-compute"},
  };
  for (const auto& [variable, sub] : caches) {
    std::error_code ec;
    fs::create_directories(dir / sub, ec);
    setenv(variable, (dir / sub).c_str(), 1);
  }
}

nlohmann::json child_probe(const StageEntry& stage, const BenchOptions& options, Backend backend, int width, int height) {
  nlohmann::json out = nlohmann::json::array();
  try {
    const SetupJob job = stage.setup(options, width, height);  // inputs made before anything is timed
    for (const auto& info : enumerate_devices(backend)) {
      nlohmann::json r{{"index", info.index}, {"name", info.name}, {"software", info.software}, {"variant", job.variant}};
      try {
        std::unique_ptr<Device> device;
        r["open_ms"] = time_ms([&] { device = open_device(backend, info.index); });
        std::unique_ptr<FrameJob> work;
        r["setup_ms"] = time_ms([&] {
          work = job.make(*device);
          work->frame();
        });
        work.reset();
        device.reset();  // the Vulkan device saves its pipeline cache here
      } catch (const std::exception& e) {
        r["error"] = e.what();
      }
      out.push_back(r);
    }
  } catch (const std::exception& e) {
    out.push_back({{"error", e.what()}});
  }
  return out;
}

void write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += std::size_t(n);
  }
}

// Runs one probe in a child; its JSON, or {"error": ...} when it failed, died or hung.
nlohmann::json run_child(const StageEntry& stage, const BenchOptions& options, Backend backend, const fs::path& caches) {
  int fds[2];
  if (::pipe(fds) != 0) return {{{"error", "pipe() failed"}}};
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return {{{"error", "fork() failed"}}};
  }
  const auto [width, height] = options.sizes.front();
  if (pid == 0) {
    ::close(fds[0]);
    point_caches_at(caches);
    std::string text;
    try {
      text = child_probe(stage, options, backend, width, height).dump();
    } catch (...) {
      text = R"([{"error":"the probe failed"}])";
    }
    write_all(fds[1], text);
    ::close(fds[1]);
    ::_exit(0);  // no static destructors: they belong to the parent
  }
  ::close(fds[1]);
  std::string text;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kChildSeconds);
  bool timed_out = false;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, int(std::min<long long>(left.count(), 1000)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    text.append(buf, std::size_t(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) return {{{"error", fmt::format("the probe ran past {} s and was stopped", kChildSeconds)}}};
  if (WIFSIGNALED(status)) return {{{"error", fmt::format("the probe process died (signal {})", WTERMSIG(status))}}};
  try {
    auto j = nlohmann::json::parse(text);
    if (j.is_array()) return j;
  } catch (const nlohmann::json::exception&) {
  }
  return {{{"error", "the probe process gave no result"}}};
}

fs::path private_folder() {
  std::random_device rd;
  for (int attempt = 0; attempt < 8; ++attempt) {
    const fs::path dir = fs::temp_directory_path() / fmt::format("aquavis-bench-caches-{}-{:08x}", ::getpid(), rd());
    std::error_code ec;
    if (fs::create_directory(dir, ec)) return dir;
  }
  throw Error(ErrorKind::io, "bench: cannot create a private cache folder under " + fs::temp_directory_path().string());
}

}  // namespace

std::vector<SetupRow> probe_setups(const BenchOptions& options, const std::vector<Backend>& backends,
                                   const std::function<void(const std::string&)>& say) {
  std::vector<SetupRow> rows;
  const auto [width, height] = options.sizes.front();
  std::vector<std::pair<const StageEntry*, Backend>> probes;
  for (const auto& name : options.stages)
    if (const StageEntry* stage = find_stage(name); stage && stage->setup)
      for (Backend b : backends)
        if (b != Backend::cpu) probes.emplace_back(stage, b);
  if (probes.empty()) return rows;
  const fs::path root = private_folder();
  for (const auto& [stage, backend] : probes) {
    const std::string label = fmt::format("setup {} {}x{} on {}", stage->name, width, height, to_string(backend));
    const fs::path caches = root / fmt::format("{}-{}", stage->name, to_string(backend));
    if (say) say(label + ": cold (empty caches, child process)");
    const auto cold = run_child(*stage, options, backend, caches);
    if (say) say(label + ": warm (the caches the cold probe filled, second child process)");
    const auto warm = run_child(*stage, options, backend, caches);
    for (std::size_t i = 0; i < cold.size(); ++i) {
      const auto& c = cold[i];
      SetupRow row;
      row.stage = std::string(stage->name);
      row.impl = std::string(to_string(backend));
      row.width = width;
      row.height = height;
      row.variant = c.value("variant", "");
      row.device = c.value("name", "");
      row.software = c.value("software", false);
      row.cold_open_ms = c.value("open_ms", 0.0);
      row.cold_setup_ms = c.value("setup_ms", 0.0);
      row.error = c.value("error", "");
      if (i < warm.size()) {
        row.warm_open_ms = warm[i].value("open_ms", 0.0);
        row.warm_setup_ms = warm[i].value("setup_ms", 0.0);
        if (row.error.empty()) row.error = warm[i].value("error", "");
      } else if (row.error.empty()) {
        row.error = "the warm probe gave no result";
      }
      // A backend without devices answers with an error and no name: a line, not a row.
      if (row.device.empty()) {
        if (say) say(label + ": skipped: " + (row.error.empty() ? "no devices" : row.error));
        continue;
      }
      if (say && row.error.empty())
        say(fmt::format("{} ({}): cold {:.0f} ms, warm {:.0f} ms (+ open {:.0f} / {:.0f} ms)", label, row.device,
                        row.cold_setup_ms, row.warm_setup_ms, row.cold_open_ms, row.warm_open_ms));
      rows.push_back(std::move(row));
    }
  }
  std::error_code ec;
  fs::remove_all(root, ec);
  return rows;
}

}  // namespace aquavis::bench
