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
  cl_kernel kernel_ = nullptr;
  std::size_t local_[2] = {1, 1};
};

ClDownscale::ClDownscale(ClDevice& device, const Spec& spec) : Downscale(spec), device_(device) {
  const std::string options =
      "-DAQV_DS_FACTOR=" + std::to_string(factor()) + " -DAQV_DS_CHANNELS=" + std::to_string(input_desc().channels);
  kernel_ = device.kernel(device.program("downscale", options), "downscale_area");
  std::size_t max_local = 0;
  AQV_CL_CHECK(clGetKernelWorkGroupInfo(kernel_, device.device_id(), CL_KERNEL_WORK_GROUP_SIZE, sizeof max_local, &max_local,
                                        nullptr));
  max_local = std::max<std::size_t>(1, max_local);
  local_[0] = device.tuning().pixel_local[0];
  local_[1] = device.tuning().pixel_local[1];
  while (local_[0] * local_[1] > max_local) {
    if (local_[1] > 1) local_[1] /= 2;
    else local_[0] = std::max<std::size_t>(1, local_[0] / 2);
  }
}

void ClDownscale::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem in = device_.image_of(src, "downscale input").mem();
  const cl_mem out = device_.image_of(dst, "downscale output").mem();
  const cl_uint in_w = static_cast<cl_uint>(input_desc().width), out_w = static_cast<cl_uint>(output_desc().width),
                out_h = static_cast<cl_uint>(output_desc().height);
  set_args(kernel_, "downscale_area", in, out, in_w, out_w, out_h);
  const std::size_t global[2] = {round_up(std::size_t(out_w), local_[0]), round_up(std::size_t(out_h), local_[1])};
  cl_event event = nullptr;
  const cl_int rc = clEnqueueNDRangeKernel(s.queue(), kernel_, 2, nullptr, global, local_, 0, nullptr, &event);
  if (rc != CL_SUCCESS) throw_cl_error("clEnqueueNDRangeKernel(downscale_area)", rc, __FILE__, __LINE__);
  s.record("downscale_area", event);
}

}  // namespace

std::unique_ptr<Downscale> make(ClDevice& device, const Downscale::Spec& spec) {
  return std::make_unique<ClDownscale>(device, spec);
}

}  // namespace aquavis::opencl
