// Enhances a stream of host frames on one device: uploads a frame and records MSRCR, one submission per
// frame. enhance() downloads the result in that submission; enhance_on_device() leaves it on the device
// for the next stages (aquavis::Pipeline: each frame crosses the bus once) and download_last() fetches it
// on demand. The MSRCR plan is made for the first frame's size and reused.
#pragma once
#include <chrono>
#include <memory>

#include "aquavis/device.hpp"
#include "aquavis/ops/msrcr.hpp"

namespace aquavis {

class FrameEnhancer {
 public:
  FrameEnhancer(Device& device, MsrcrParams params);
  // Throws Error(invalid_argument) when the frame's size or channels differ from the first frame's.
  HostImage enhance(ConstImageView frame, std::chrono::milliseconds timeout = std::chrono::seconds(30));
  // The same without the download: the enhanced frame stays on the device (finished, so any stream of
  // this device may read it), valid until the next enhance call. Same errors as enhance().
  const DeviceImage& enhance_on_device(ConstImageView frame, std::chrono::milliseconds timeout = std::chrono::seconds(30));
  // The last enhanced frame on the device (either entry point). Throws Error(invalid_argument) before the first frame.
  const DeviceImage& last_on_device() const;
  // Downloads the last enhanced frame now, in a submission of its own (last_timings() then describe it).
  HostImage download_last(std::chrono::milliseconds timeout = std::chrono::seconds(30));
  std::vector<DispatchTiming> last_timings() const;  // device time of the last submission (GPU backends)

 private:
  void record(ConstImageView frame);  // plan or check, upload, MSRCR: recorded, not submitted

  Device& device_;
  MsrcrParams params_;
  std::unique_ptr<Msrcr> msrcr_;
  std::unique_ptr<DeviceImage> src_, dst_;
  std::unique_ptr<Stream> stream_;
};

}  // namespace aquavis
