// Moving-target detection on one device: the background model's update and classification, the mask's
// morphology and its connected regions all run on the device; only the regions (and the mask, when
// asked for) come back. Optionally on a frame reduced by an integer factor (the idle mode of the
// earlier prototype, 160x120), with the regions mapped back to full-frame coordinates.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "aquavis/device.hpp"
#include "aquavis/ops/background_model.hpp"
#include "aquavis/ops/downscale.hpp"
#include "aquavis/ops/mask_regions.hpp"
#include "aquavis/reference/regions.hpp"

namespace aquavis {

enum class TargetRule {
  largest,           // the largest region (ties: the lowest label)
  nearest_center,    // the region whose centroid is nearest the image centre
  nearest_previous,  // nearest the previous frame's target (the largest when there was none)
};

struct DetectorParams {
  BackgroundParams background;
  RegionParams regions;  // min_area in full-frame pixels (divided by downscale^2 for the reduced mask)
  TargetRule target = TargetRule::largest;
  int downscale = 1;  // detect on the frame reduced by this factor (area mean), 1..AQV_DOWNSCALE_MAX_FACTOR
  // The global-change guard: when more than this share of the pixels (of the region of interest) is
  // foreground after morphology -- a cloud, auto-exposure, the robot moving -- the frame reports no
  // regions and the model starts learning again. 1 switches the guard off.
  double global_change_fraction = 0.5;
  bool download_mask = true;  // Detection::mask; off saves the download when only regions are wanted

  bool operator==(const DetectorParams&) const = default;
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const DetectorParams& params);

struct Detection {
  // After morphology (and, with regions.mask_min_area, without the regions below min_area), 255 =
  // foreground, at the detection resolution (frame / scale).
  HostImage mask;
  int scale = 1;   // the downscale factor: mask pixel (x, y) covers frame pixels [x*s, x*s+s) x [y*s, y*s+s)
  std::vector<reference::Region> regions;   // full-frame coordinates, canonical labels, sorted by label
  std::optional<reference::Region> target;  // chosen by DetectorParams::target
  double foreground_fraction = 0;           // share of foreground pixels after morphology (before mask_min_area)
  bool global_change = false;               // the guard fired: no regions, the model re-learns
};

// The mask at the full frame size (each mask pixel repeated over its s x s block; the rows and columns
// the downscaling left out are background): what --masks writes and CDnet scoring reads.
HostImage full_frame_mask(const Detection& detection, const ImageDesc& frame);

class Detector {
 public:
  Detector(Device& device, DetectorParams params);
  // 255 inside the region of interest, 0 outside, at the full frame size; nothing outside it is ever
  // foreground. Set before or between frames.
  void set_roi(ConstImageView roi);
  // A frame already on this detector's device (finished; read during the call only): nothing is uploaded.
  // Throws Error(invalid_argument) naming both descs when it differs from the first frame's.
  Detection detect(const DeviceImage& frame);
  // A host frame: uploaded into the detector's own image, in the same submission as the detection.
  Detection detect(ConstImageView frame);
  // Device time of the last detect's submission (the upload included for a host frame); empty on the CPU backend.
  std::vector<DispatchTiming> last_timings() const { return timings_; }
  BackgroundModel& model() { return *model_; }
  const DetectorParams& params() const { return params_; }

 private:
  void plan(const ImageDesc& frame);
  void prepare(const ImageDesc& frame);  // plans on the first frame, else checks the frame's desc
  void choose_target(Detection& d, const ImageDesc& detect_desc);

  Device& device_;
  DetectorParams params_;
  ImageDesc frame_desc_{};
  std::unique_ptr<Stream> stream_;
  std::unique_ptr<Downscale> downscale_;
  std::unique_ptr<BackgroundModel> model_;
  std::unique_ptr<MaskRegions> regions_;
  std::unique_ptr<DeviceImage> frame_, reduced_, mask_, roi_;
  HostImage pending_roi_;  // set before the first frame
  std::int64_t roi_pixels_ = 0;
  std::optional<reference::Region> previous_target_;
  std::vector<DispatchTiming> timings_;
};

}  // namespace aquavis
