// Bilinear demosaicing on OpenCL: kernels/opencl/debayer.cl, one dispatch, "debayer_bilinear", one
// work-item per output pixel in the tuning's per-pixel work-groups; the layout travels as its colour
// table (reference::bayer_table). Sizes are checked by the family (host/src/ops/debayer.cpp).
#include "aquavis/ops/debayer.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

class ClDebayer final : public Debayer {
 public:
  ClDebayer(ClDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;

 private:
  ClDevice& device_;
  KernelHandle kernel_;
  std::size_t local_[2] = {1, 1};
};

ClDebayer::ClDebayer(ClDevice& device, const Spec& spec) : Debayer(spec), device_(device) {
  kernel_ = device.create_kernel(device.program("debayer", ""), "debayer_bilinear");
  local_[0] = device.tuning().pixel_local[0];
  local_[1] = device.tuning().pixel_local[1];
  fit_work_group(local_, device.max_work_group(kernel_.get()));
}

void ClDebayer::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem in = device_.image_of(src, "debayer input").mem();
  const cl_mem out = device_.image_of(dst, "debayer output").mem();
  const cl_uint w = static_cast<cl_uint>(output_desc().width), h = static_cast<cl_uint>(output_desc().height);
  const cl_uint table = reference::bayer_table(pattern());
  set_args(kernel_.get(), "debayer_bilinear", in, out, w, h, table);
  const std::size_t global[2] = {round_up(std::size_t(w), local_[0]), round_up(std::size_t(h), local_[1])};
  s.dispatch("debayer_bilinear", kernel_.get(), 2, global, local_);
}

}  // namespace

std::unique_ptr<Debayer> make(ClDevice& device, const Debayer::Spec& spec) { return std::make_unique<ClDebayer>(device, spec); }

}  // namespace aquavis::opencl
