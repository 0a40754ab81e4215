// The siam-features family: the Siamese tracker's hand-made feature maps of crops of a frame
// (reference::siam::crop_features). Checks live in host/src/ops/siam_features.cpp.
#pragma once
#include <memory>
#include <vector>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/siam_features.hpp"

namespace aquavis {

class SiamFeatures {
 public:
  struct Spec {
    ImageDesc frame;    // 8-bit grey or B,G,R
    int cells = 0;      // per side of every crop's maps, 1..64
    int max_crops = 1;  // crops a call, 1..64
  };
  static constexpr const char* family = "siam features";
  static void check(const Spec& spec);

  virtual ~SiamFeatures() = default;
  // Records the maps of `crops` (1..max_crops()) of `frame` (frame_desc()) into the first crops.size()
  // maps of `out`, a {count >= crops.size(), AQV_SIAM_CHANNELS, cells(), cells()} tensor.
  void enqueue(Stream& stream, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
               reference::siam::FillColour fill, DeviceTensor& out);
  const ImageDesc& frame_desc() const { return spec_.frame; }
  int cells() const { return spec_.cells; }
  int max_crops() const { return spec_.max_crops; }

 protected:
  explicit SiamFeatures(const Spec& spec) : spec_(spec) {}
  virtual void record(Stream& stream, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
                      reference::siam::FillColour fill, DeviceTensor& out) = 0;

 private:
  Spec spec_;
};

inline std::unique_ptr<SiamFeatures> make_siam_features(Device& device, const ImageDesc& frame, int cells, int max_crops) {
  return make_op<SiamFeatures>(device, {frame, cells, max_crops});
}

}  // namespace aquavis
