// Moving-target detection on one device: background model update and classification on the device,
// the mask downloaded, then 3x3 opening and connected regions (today on the host, from the reference;
// on-device post-processing is the next step of issue 3).
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "aquavis/device.hpp"
#include "aquavis/reference/regions.hpp"

namespace aquavis {

struct DetectorParams {
  BackgroundParams background;
  int erosions = 1;          // 3x3 erosions, then
  int dilations = 1;         // 3x3 dilations
  std::int64_t min_area = 20;  // regions smaller than this (pixels) are dropped
};

struct Detection {
  HostImage mask;                             // after post-processing, 255 = foreground
  std::vector<reference::Region> regions;     // canonical labels, sorted by label
  std::optional<reference::Region> target;    // the largest region
};

class Detector {
 public:
  Detector(Device& device, DetectorParams params);
  // Throws Error(invalid_argument) when a frame's size or channels differ from the first frame's.
  Detection detect(ConstImageView frame);
  BackgroundModel& model() { return *model_; }

 private:
  Device& device_;
  DetectorParams params_;
  std::unique_ptr<BackgroundModel> model_;
  std::unique_ptr<DeviceImage> frame_, mask_;
  std::unique_ptr<Stream> stream_;
};

}  // namespace aquavis
