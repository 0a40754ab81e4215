// The remap family: bilinear remapping with fixed-point weights (reference::remap_bilinear), the
// rectification of stereo pairs. The maps are uploaded once, when the op is made; each enqueue remaps one
// image. Checks live in host/src/ops/remap.cpp.
#pragma once
#include <memory>

#include "aquavis/op_table.hpp"
#include "aquavis/reference/remap.hpp"

namespace aquavis {

class Remap {
 public:
  struct Spec {
    ImageDesc input;            // 8-bit, 1 to 4 channels
    reference::RemapMaps maps;  // one source position per output pixel: the output's size
  };
  static constexpr const char* family = "remap";
  static void check(const Spec& spec);  // reference::remapped_desc's rules

  virtual ~Remap() = default;
  void enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst);
  const ImageDesc& input_desc() const { return input_; }
  const ImageDesc& output_desc() const { return output_; }

 protected:
  explicit Remap(const Spec& spec);
  virtual void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) = 0;

 private:
  ImageDesc input_, output_;
};

inline std::unique_ptr<Remap> make_remap(Device& device, const ImageDesc& input, reference::RemapMaps maps) {
  return make_op<Remap>(device, {input, std::move(maps)});
}

}  // namespace aquavis
