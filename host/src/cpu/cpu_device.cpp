// The CPU backend: images in host memory, work done when it is recorded (the stream is synchronous).
#include "cpu_device.hpp"

#include <cstring>
#include <fstream>
#include <thread>

#include "../core/backends.hpp"
#include "aquavis/error.hpp"
#include "cpu_siam.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {

const OpTable& op_table();  // cpu_ops.cpp

namespace {

class CpuStream final : public Stream {
 public:
  void submit() override {}
  void wait(std::chrono::milliseconds) override {}
  std::vector<DispatchTiming> timings() const override { return {}; }
};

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

CpuDevice::CpuDevice(const DeviceOptions& options) : arena_(options.cpu_threads) {
  info_.backend = Backend::cpu;
  info_.index = 0;
  info_.name = cpu_model_name();
  info_.vendor = "host";
  info_.driver = "aquavis C++ (oneTBB, " + std::to_string(arena_.threads()) + " threads)";
  info_.software = true;
  info_.compute_units = std::thread::hardware_concurrency();
}

std::unique_ptr<Stream> CpuDevice::create_stream() { return std::make_unique<CpuStream>(); }
const OpTable& CpuDevice::op_table() const { return cpu::op_table(); }

std::unique_ptr<DeviceImage> CpuDevice::new_image(const ImageDesc& desc) { return std::make_unique<CpuImage>(desc); }

void CpuDevice::record_upload(Stream&, ConstImageView src, DeviceImage& dst) { copy_rows(src, as_cpu(dst).pixels.view()); }

void CpuDevice::record_download(Stream&, const DeviceImage& src, ImageView dst) { copy_rows(as_cpu(src).pixels.view(), dst); }

std::unique_ptr<DeviceTensor> CpuDevice::new_tensor(const reference::TensorShape& shape) {
  return std::make_unique<CpuTensor>(shape);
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
