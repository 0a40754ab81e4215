// The MSRCR family: multi-scale retinex with colour restoration, planned for one input size (see
// reference/msrcr.hpp). Checks live in host/src/ops/msrcr.cpp; each backend implements record().
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "aquavis/msrcr_params.hpp"
#include "aquavis/op_table.hpp"

namespace aquavis {

class Msrcr {
 public:
  struct Spec {
    MsrcrParams params;
    ImageDesc input;
  };
  static constexpr const char* family = "MSRCR";
  static void check(const Spec& spec);  // valid params, an 8-bit input

  virtual ~Msrcr() = default;
  // Records the enhancement of src (the plan's input desc) into dst (its output desc).
  void enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst);
  // Records downloads of the float intermediates of the last enqueue, valid after stream.wait():
  // blurred planes [c][s][y][x], retinex values [c][y][x], balance bounds [c][lo,hi].
  virtual void enqueue_read_intermediates(Stream& stream, std::vector<float>& blurred, std::vector<float>& retinex,
                                          std::vector<std::uint32_t>& bounds) = 0;
  virtual ImageDesc input_desc() const = 0;
  virtual ImageDesc output_desc() const = 0;

 protected:
  virtual void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) = 0;
};

inline std::unique_ptr<Msrcr> make_msrcr(Device& device, const MsrcrParams& params, const ImageDesc& input) {
  return make_op<Msrcr>(device, {params, input});
}

}  // namespace aquavis
