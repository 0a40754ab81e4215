// The downscale family: area-mean downscaling by an integer factor (reference::downscale_area), the
// reduced-frame detection mode. Checks live in host/src/ops/downscale.cpp.
#pragma once
#include <memory>

#include "aquavis/op_table.hpp"

namespace aquavis {

class Downscale {
 public:
  struct Spec {
    ImageDesc input;
    int factor = 1;
  };
  static constexpr const char* family = "downscale";
  static void check(const Spec& spec);  // reference::downscaled_desc's rules, 1 to 4 channels

  virtual ~Downscale() = default;
  void enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst);
  const ImageDesc& input_desc() const { return input_; }
  const ImageDesc& output_desc() const { return output_; }
  int factor() const { return factor_; }

 protected:
  explicit Downscale(const Spec& spec);
  virtual void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) = 0;

 private:
  ImageDesc input_, output_;
  int factor_;
};

inline std::unique_ptr<Downscale> make_downscale(Device& device, const ImageDesc& input, int factor) {
  return make_op<Downscale>(device, {input, factor});
}

}  // namespace aquavis
