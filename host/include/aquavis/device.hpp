// The device layer: one small interface of resources, three implementations (CPU, Vulkan, OpenCL), chosen
// at run time. The caller owns the Device; images, streams and ops it creates must not outlive it. The op
// families are in aquavis/ops/*.hpp.
#pragma once
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aquavis/image.hpp"
#include "aquavis/reference/xcorr.hpp"

namespace aquavis {

enum class Backend { cpu, vulkan, opencl };
std::string_view to_string(Backend backend);
std::optional<Backend> parse_backend(std::string_view name);

struct DeviceInfo {
  Backend backend = Backend::cpu;
  int index = 0;                  // index among the devices of its backend (--device N)
  std::string name;
  std::string vendor;
  std::string driver;             // driver name and version
  std::string api_version;        // Vulkan or OpenCL version the device offers
  bool software = false;          // a CPU-emulated device (lavapipe, PoCL, the CPU backend)
  bool gpu = false;               // a hardware GPU
  std::uint64_t memory_bytes = 0;
  std::uint64_t max_allocation_bytes = 0;
  std::uint32_t max_workgroup_size = 0;
  std::uint32_t compute_units = 0;
  std::uint32_t subgroup_size = 0;  // 0 when unknown; never assumed by kernels
  double timestamp_period_ns = 0;   // Vulkan: ns per timestamp tick
};

// A device-resident image: tightly packed rows; its layout is the backend's business.
class DeviceImage {
 public:
  virtual ~DeviceImage() = default;
  const ImageDesc& desc() const { return desc_; }

 protected:
  explicit DeviceImage(const ImageDesc& desc) : desc_(desc) {}

 private:
  ImageDesc desc_;
};

struct DispatchTiming {
  std::string name;  // kernel or transfer name
  double ms = 0;     // device time from timestamps / profiling events
};

// A queue of recorded work. Everything recorded between two submit() calls goes to the device at once
// (Vulkan: one command buffer, one vkQueueSubmit). wait() throws Error(timeout) when it expires.
class Stream {
 public:
  virtual ~Stream() = default;
  virtual void submit() = 0;
  virtual void wait(std::chrono::milliseconds timeout) = 0;
  // Device time of each recorded step of the last completed submission (empty on the CPU backend).
  virtual std::vector<DispatchTiming> timings() const = 0;
  void finish(std::chrono::milliseconds timeout = std::chrono::seconds(30)) { submit(); wait(timeout); }
};

// A float tensor [count][channels][height][width] in device memory: feature maps, correlation kernels
// and responses of the Siamese tracker, passed between its ops without a trip to the host.
class DeviceTensor {
 public:
  virtual ~DeviceTensor() = default;
  const reference::TensorShape& shape() const { return shape_; }

 protected:
  explicit DeviceTensor(const reference::TensorShape& shape) : shape_(shape) {}

 private:
  reference::TensorShape shape_;
};

class OpTable;

// A device's resources: streams, images, tensors and the transfers between them and the host. The kernel
// families (aquavis/ops/*.hpp) are made by free make_<family>(Device&, ...) functions from the table of
// op makers its backend registers (op_table.hpp). The public calls check their arguments once, here, then
// call the backend's protected hook.
// Thread-safe: any number of threads may create and use objects on one device at once. The objects it
// makes (streams, images, tensors, ops) are thread-compatible: one thread at a time each
// (docs/architecture.md, "Threads").
class Device {
 public:
  virtual ~Device() = default;
  virtual const DeviceInfo& info() const = 0;
  virtual std::unique_ptr<Stream> create_stream() = 0;
  // Throws Error(invalid_argument) for an empty or unsupported desc.
  std::unique_ptr<DeviceImage> create_image(const ImageDesc& desc);
  // Reads `src` now (the caller may reuse it at once) and records the copy to `dst`.
  void upload(Stream& stream, ConstImageView src, DeviceImage& dst);
  // Records the copy of `src`; `dst` holds the pixels after stream.wait() returns and must stay alive.
  void download(Stream& stream, const DeviceImage& src, ImageView dst);
  // Throws Error(invalid_argument) for a shape with an empty dimension.
  std::unique_ptr<DeviceTensor> create_tensor(const reference::TensorShape& shape);
  // Reads shape().elements() floats from `src` now and records the copy into `dst`.
  void upload_tensor(Stream& stream, const float* src, DeviceTensor& dst);
  // Records the copy of `src` into `dst` (shape().elements() floats), valid after stream.wait().
  void download_tensor(Stream& stream, const DeviceTensor& src, float* dst);

  // The op makers of this device's backend, and the device they are made on: a decorator that wraps
  // another device returns the wrapped one, so ops are always the backend's own.
  virtual const OpTable& op_table() const = 0;
  virtual Device& backend_device() { return *this; }

 protected:
  // The backend's hooks, called with checked arguments (descs match, pointers are not null).
  virtual std::unique_ptr<DeviceImage> new_image(const ImageDesc& desc) = 0;
  virtual void record_upload(Stream& stream, ConstImageView src, DeviceImage& dst) = 0;
  virtual void record_download(Stream& stream, const DeviceImage& src, ImageView dst) = 0;
  virtual std::unique_ptr<DeviceTensor> new_tensor(const reference::TensorShape& shape) = 0;
  virtual void record_upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) = 0;
  virtual void record_download_tensor(Stream& stream, const DeviceTensor& src, float* dst) = 0;
};

enum class LogLevel { debug, info, warning, error };
// Where a device reports what does not stop it: a cache it cannot use, a platform it skips, every
// Vulkan validation message. Called from any thread, possibly from a driver's callback; must not throw.
using LogSink = std::function<void(LogLevel level, std::string_view message)>;
// The sink an empty DeviceOptions::log stands for: spdlog's default logger (the CLI's is stderr).
void log_to_spdlog(LogLevel level, std::string_view message);

// How a device is opened: everything a backend needs to know from outside. Backends read no environment
// variable; from_environment() is the one place that maps the documented ones onto these fields (the CLI,
// the tests and the bench use it; an embedder sets the fields itself).
struct DeviceOptions {
  int cpu_threads = 0;             // CPU backend: threads of its oneTBB arena; 0: one per CPU the process may use
  bool vulkan_validation = false;  // Vulkan: VK_LAYER_KHRONOS_validation; every message logged and counted
                                   // (aquavis/vulkan.hpp); opening fails when the layer is not installed
  std::string cache_dir;           // Vulkan pipeline cache and OpenCL program binaries; empty: no disk cache
  std::string opencl_tuning;       // OpenCL work shapes for measurements ("vec=1,unroll=1,fused=0,parts=0"
                                   // runs the GPU code path on a CPU device); empty: chosen per device
  LogSink log;                     // empty: log_to_spdlog
  std::uint64_t cpu_memory_limit = 0;  // CPU backend: bytes its images, tensors and scratch may hold in all;
                                       // a larger input is Error(invalid_argument) up front. 0: half the
                                       // physical memory, at most half the address-space limit (ulimit -v)

  // OMP_NUM_THREADS (its first level), AQUAVIS_VULKAN_VALIDATION=1, AQUAVIS_CACHE_DIR (else
  // $XDG_CACHE_HOME/aquavis, else $HOME/.cache/aquavis), AQUAVIS_OPENCL_TUNING, AQUAVIS_CPU_MEMORY_LIMIT
  // (bytes, or with a K, M or G suffix: 512M); throws Error(invalid_argument) for a malformed one.
  static DeviceOptions from_environment();
};

// Every device of every backend; backends that fail to load add a line to `problems` instead. `options`
// shape what is listed (the CPU device's thread count), not which devices exist.
std::vector<DeviceInfo> enumerate_devices(std::vector<std::string>* problems = nullptr, const DeviceOptions& options = {});
std::vector<DeviceInfo> enumerate_devices(Backend backend, const DeviceOptions& options = {});
// Throws Error(backend_unavailable) naming the backend and index when there is no such device.
std::unique_ptr<Device> open_device(Backend backend, int index = 0, const DeviceOptions& options = {});

// The default choice: a hardware GPU through Vulkan, else through OpenCL, else the CPU backend.
struct DefaultDevice {
  std::unique_ptr<Device> device;
  std::string reason;  // one line saying what was taken and why
};
DefaultDevice open_default_device(const DeviceOptions& options = {});

std::string describe(const DeviceInfo& info);  // one line: backend, index, name, kind, key limits
std::string to_string(const reference::TensorShape& shape);  // "NxCxHxW"

}  // namespace aquavis
