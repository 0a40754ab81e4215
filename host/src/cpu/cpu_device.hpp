// The CPU backend's device and images (internal to host/src/cpu): images in host memory, work done when
// it is recorded (the stream is synchronous).
#pragma once
#include "aquavis/device.hpp"
#include "cpu_threads.hpp"

namespace aquavis::cpu {

class CpuImage final : public DeviceImage {
 public:
  explicit CpuImage(const ImageDesc& d) : DeviceImage(d), pixels(d) {}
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

 protected:
  std::unique_ptr<DeviceImage> new_image(const ImageDesc& desc) override;
  void record_upload(Stream& stream, ConstImageView src, DeviceImage& dst) override;
  void record_download(Stream& stream, const DeviceImage& src, ImageView dst) override;
  std::unique_ptr<DeviceTensor> new_tensor(const reference::TensorShape& shape) override;
  void record_upload_tensor(Stream& stream, const float* src, DeviceTensor& dst) override;
  void record_download_tensor(Stream& stream, const DeviceTensor& src, float* dst) override;

 private:
  DeviceInfo info_;
  Arena arena_;
};

}  // namespace aquavis::cpu
