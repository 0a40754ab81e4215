// The CPU backend's device and images (internal to host/src/cpu): images in host memory, work done when
// it is recorded (the stream is synchronous).
#pragma once
#include "aquavis/device.hpp"
#include "cpu_memory.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {

class CpuImage final : public DeviceImage {
 public:
  CpuImage(const ImageDesc& d, Reservation memory) : DeviceImage(d), memory_(std::move(memory)), pixels(d) {}

 private:
  Reservation memory_;  // held against the device's MemoryBudget for the image's life

 public:
  HostImage pixels;
};

// Throw Error(invalid_argument) for an image of another backend.
CpuImage& as_cpu(DeviceImage& image);
const CpuImage& as_cpu(const DeviceImage& image);

class CpuDevice final : public Device {
 public:
  explicit CpuDevice(const DeviceOptions& options);
  const DeviceInfo& info() const override { return info_; }
  std::unique_ptr<Stream> create_stream() override;
  const OpTable& op_table() const override;
  // The arena every kernel of this device runs in.
  Arena& arena() { return arena_; }
  // The memory guard: images, tensors and image-sized scratch reserve their bytes here first.
  MemoryBudget& memory() { return memory_; }

 protected:
  std::unique_ptr<DeviceImage> new_image(const ImageDesc& desc) override;
  void record_upload(Stream& stream, ConstImageView src, DeviceImage& dst) override;
  void record_download(Stream& stream, const DeviceImage& src, ImageView dst) override;
  std::unique_ptr<DeviceTensor> new_tensor(const reference::TensorShape& shape) override;
  void record_upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) override;
  void record_download_tensor(Stream& stream, const DeviceTensor& src, float* dst) override;

 private:
  DeviceInfo info_;
  MemoryBudget memory_;
  Arena arena_;
};

}  // namespace aquavis::cpu
