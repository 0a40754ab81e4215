// The debayer family: bilinear demosaicing of a Bayer mosaic to BGR (reference::debayer_bilinear), for
// raw cameras ahead of rectification. Checks live in host/src/ops/debayer.cpp.
#pragma once
#include <memory>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/debayer.hpp"

namespace aquavis {

class Debayer {
 public:
  struct Spec {
    ImageDesc input;  // 8-bit, 1 channel, at least 3 x 3
    reference::BayerPattern pattern = reference::BayerPattern::bg;
  };
  static constexpr const char* family = "debayer";
  static void check(const Spec& spec);  // reference::debayered_desc's rules

  virtual ~Debayer() = default;
  void enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst);
  const ImageDesc& input_desc() const { return input_; }
  const ImageDesc& output_desc() const { return output_; }  // the input's size, 3 channels (B, G, R)
  reference::BayerPattern pattern() const { return pattern_; }

 protected:
  explicit Debayer(const Spec& spec);
  virtual void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) = 0;

 private:
  ImageDesc input_, output_;
  reference::BayerPattern pattern_;
};

inline std::unique_ptr<Debayer> make_debayer(Device& device, const ImageDesc& input, reference::BayerPattern pattern) {
  return make_op<Debayer>(device, {input, pattern});
}

}  // namespace aquavis
