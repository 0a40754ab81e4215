// Area-mean downscaling on OpenCL (the reduced-frame detection mode): kernels/opencl/downscale.cl,
// specialised per factor and channel count so that its block loops have constant trip counts. One
// dispatch, "downscale_area", one work-item per output pixel in the tuning's per-pixel work-groups; the
// sizes, the factor and the channels are checked by the family (host/src/ops/downscale.cpp).
#include <algorithm>
#include <string>

#include "aquavis/ops/downscale.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

class ClDownscale final : public Downscale {
 public:
  ClDownscale(ClDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;

 private:
  ClDevice& device_;
  KernelHandle kernel_;
  std::size_t local_[2] = {1, 1};
};

ClDownscale::ClDownscale(ClDevice& device, const Spec& spec) : Downscale(spec), device_(device) {
  const std::string options =
      "-DAQV_DS_FACTOR=" + std::to_string(factor()) + " -DAQV_DS_CHANNELS=" + std::to_string(input_desc().channels);
  kernel_ = device.create_kernel(device.program("downscale", options), "downscale_area");
  local_[0] = device.tuning().pixel_local[0];
  local_[1] = device.tuning().pixel_local[1];
  fit_work_group(local_, device.max_work_group(kernel_.get()));
}

void ClDownscale::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem in = device_.image_of(src, "downscale input").mem();
  const cl_mem out = device_.image_of(dst, "downscale output").mem();
  const cl_uint in_w = static_cast<cl_uint>(input_desc().width), out_w = static_cast<cl_uint>(output_desc().width),
                out_h = static_cast<cl_uint>(output_desc().height);
  set_args(kernel_.get(), "downscale_area", in, out, in_w, out_w, out_h);
  const std::size_t global[2] = {round_up(std::size_t(out_w), local_[0]), round_up(std::size_t(out_h), local_[1])};
  s.dispatch("downscale_area", kernel_.get(), 2, global, local_);
}

}  // namespace

std::unique_ptr<Downscale> make(ClDevice& device, const Downscale::Spec& spec) {
  return std::make_unique<ClDownscale>(device, spec);
}

}  // namespace aquavis::opencl
