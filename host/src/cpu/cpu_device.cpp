// The CPU backend: images in host memory, work done when it is recorded (the stream is synchronous).
#include "cpu_device.hpp"

#include <cstring>
#include <new>
#include <fstream>
#include <thread>

#include "../core/backends.hpp"
#include "../core/fault_injection.hpp"
#include "aquavis/error.hpp"
#include "cpu_siam.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {

const OpTable& op_table();  // cpu_ops.cpp

namespace {

// Work is done as it is recorded, so submit and wait have nothing to do and nothing that can fail. They
// are still the CPU's submit and wait fault-injection points (core/fault_injection.hpp), so that the
// CLI's handling of a failed submit or a wait that times out is tested on this backend too.
class CpuStream final : public Stream {
 public:
  void submit() override {
    if (fault_injection::fails(fault_injection::Point::submit))
      throw Error(ErrorKind::device, "CPU stream submit failed: injected fault (AQUAVIS_INJECT_FAULT)");
  }
  void wait(std::chrono::milliseconds timeout) override {
    switch (fault_injection::check(fault_injection::Point::wait)) {
      case fault_injection::Effect::none: return;
      case fault_injection::Effect::fail:
        throw Error(ErrorKind::device, "CPU stream wait (Stream::wait) failed: injected fault (AQUAVIS_INJECT_FAULT)");
      case fault_injection::Effect::timeout:
        throw Error(ErrorKind::timeout, "CPU stream wait (Stream::wait) timed out after " + std::to_string(timeout.count()) +
                                            " ms: injected fault (AQUAVIS_INJECT_FAULT)");
    }
  }
  std::vector<DispatchTiming> timings() const override { return {}; }
};

// Makes a CPU image or tensor: its bytes reserved against the memory guard first, then allocated. An
// allocation that still fails (the guard's limit set above what the process may really have) is
// Error(device) naming the object and its size; the alloc fault-injection point stands for that failure.
template <typename Object, typename Shape>
std::unique_ptr<Object> allocate(MemoryBudget& memory, const Shape& shape, std::uint64_t bytes, const std::string& what) {
  Reservation reservation = memory.reserve(bytes, what);
  try {
    if (fault_injection::fails(fault_injection::Point::alloc)) throw std::bad_alloc();
    return std::make_unique<Object>(shape, std::move(reservation));
  } catch (const std::bad_alloc&) {
    throw Error(ErrorKind::device, "CPU backend: allocating " + what + " (" + std::to_string(bytes) +
                                       " bytes) failed: std::bad_alloc (operator new)");
  }
}

void copy_rows(ConstImageView src, ImageView dst) {
  const std::size_t row = src.desc.row_bytes();
  for (int y = 0; y < src.desc.height; ++y) std::memcpy(dst.row(y), src.row(y), row);
}

std::string cpu_model_name() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      auto pos = line.find(':');
      if (pos != std::string::npos) return line.substr(pos + 2);
    }
  return "host CPU";
}

}  // namespace

CpuImage& as_cpu(DeviceImage& image) {
  auto* p = dynamic_cast<CpuImage*>(&image);
  if (!p) throw Error(ErrorKind::invalid_argument, "image belongs to another device than the CPU backend");
  return *p;
}
const CpuImage& as_cpu(const DeviceImage& image) { return as_cpu(const_cast<DeviceImage&>(image)); }

CpuDevice::CpuDevice(const DeviceOptions& options) : memory_(options.cpu_memory_limit), arena_(options.cpu_threads) {
  info_.backend = Backend::cpu;
  info_.index = 0;
  info_.name = cpu_model_name();
  info_.vendor = "host";
  info_.driver = "aquavis C++ (oneTBB, " + std::to_string(arena_.threads()) + " threads)";
  info_.software = true;
  info_.compute_units = std::thread::hardware_concurrency();
  info_.memory_bytes = memory_.limit();
  info_.max_allocation_bytes = memory_.limit();
}

std::unique_ptr<Stream> CpuDevice::create_stream() { return std::make_unique<CpuStream>(); }
const OpTable& CpuDevice::op_table() const { return cpu::op_table(); }

std::unique_ptr<DeviceImage> CpuDevice::new_image(const ImageDesc& desc) {
  return allocate<CpuImage>(memory_, desc, desc.bytes(), "CPU image " + to_string(desc));
}

void CpuDevice::record_upload(Stream&, ConstImageView src, DeviceImage& dst) { copy_rows(src, as_cpu(dst).pixels.view()); }

void CpuDevice::record_download(Stream&, const DeviceImage& src, ImageView dst) { copy_rows(as_cpu(src).pixels.view(), dst); }

std::unique_ptr<DeviceTensor> CpuDevice::new_tensor(const reference::TensorShape& shape) {
  return allocate<CpuTensor>(memory_, shape, std::uint64_t(shape.elements()) * sizeof(float), "CPU tensor " + to_string(shape));
}

void CpuDevice::record_upload_tensor(Stream&, const float* src, DeviceTensor& dst) {
  std::vector<float>& v = as_cpu(dst).values;
  std::copy(src, src + v.size(), v.begin());
}

void CpuDevice::record_download_tensor(Stream&, const DeviceTensor& src, float* dst) {
  const std::vector<float>& v = as_cpu(src).values;
  std::copy(v.begin(), v.end(), dst);
}

}  // namespace aquavis::cpu

namespace aquavis {

std::vector<DeviceInfo> cpu_devices(const DeviceOptions& options) { return {cpu::CpuDevice(options).info()}; }
std::unique_ptr<Device> open_cpu_device(int index, const DeviceOptions& options) {
  if (index != 0) throw Error(ErrorKind::backend_unavailable, "the cpu backend has one device, 0");
  return std::make_unique<cpu::CpuDevice>(options);
}

}  // namespace aquavis
