// Enhances a stream of host frames on one device: uploads a frame, records MSRCR, downloads the result,
// one submission per frame. The MSRCR plan is made for the first frame's size and reused.
#pragma once
#include <chrono>
#include <memory>

#include "aquavis/device.hpp"

namespace aquavis {

class FrameEnhancer {
 public:
  FrameEnhancer(Device& device, MsrcrParams params);
  // Throws Error(invalid_argument) when the frame's size or channels differ from the first frame's.
  HostImage enhance(ConstImageView frame, std::chrono::milliseconds timeout = std::chrono::seconds(30));
  std::vector<DispatchTiming> last_timings() const;  // device time of the last frame (GPU backends)

 private:
  Device& device_;
  MsrcrParams params_;
  std::unique_ptr<Msrcr> msrcr_;
  std::unique_ptr<DeviceImage> src_, dst_;
  std::unique_ptr<Stream> stream_;
};

}  // namespace aquavis
