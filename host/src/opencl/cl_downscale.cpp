// Area-mean downscaling on OpenCL (the reduced-frame detection mode): kernels/opencl/downscale.cl,
// specialised per factor and channel count so that its block loops have constant trip counts. One
// dispatch, "downscale_area", one work-item per output pixel in the tuning's per-pixel work-groups; the
// sizes and the factor are checked by reference::downscaled_desc, as on every backend.
#include <algorithm>
#include <string>

#include "aquavis/reference/downscale.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

class ClDownscale final : public Downscale {
 public:
  ClDownscale(ClDevice& device, const ImageDesc& input, int factor);
  void enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;
  ImageDesc input_desc() const override { return input_; }
  ImageDesc output_desc() const override { return output_; }

 private:
  ClDevice& device_;
  ImageDesc input_, output_;
  cl_kernel kernel_ = nullptr;
  std::size_t local_[2] = {1, 1};
};

ClDownscale::ClDownscale(ClDevice& device, const ImageDesc& input, int factor)
    : device_(device), input_(input), output_(reference::downscaled_desc(input, factor)) {
  if (input.channels < 1 || input.channels > 4)
    throw Error(ErrorKind::invalid_argument, "downscaling takes 1 to 4 channels, got " + to_string(input));
  const std::string options = "-DAQV_DS_FACTOR=" + std::to_string(factor) + " -DAQV_DS_CHANNELS=" + std::to_string(input.channels);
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

void ClDownscale::enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  if (!(src.desc() == input_) || !(dst.desc() == output_))
    throw Error(ErrorKind::invalid_argument, "downscale planned for " + to_string(input_) + " -> " + to_string(output_) +
                                                 " got " + to_string(src.desc()) + " -> " + to_string(dst.desc()));
  ClStream& s = device_.stream_of(stream);
  const cl_mem in = device_.image_of(src, "downscale input").mem();
  const cl_mem out = device_.image_of(dst, "downscale output").mem();
  const cl_uint in_w = static_cast<cl_uint>(input_.width), out_w = static_cast<cl_uint>(output_.width),
                out_h = static_cast<cl_uint>(output_.height);
  set_args(kernel_, "downscale_area", in, out, in_w, out_w, out_h);
  const std::size_t global[2] = {round_up(std::size_t(out_w), local_[0]), round_up(std::size_t(out_h), local_[1])};
  cl_event event = nullptr;
  const cl_int rc = clEnqueueNDRangeKernel(s.queue(), kernel_, 2, nullptr, global, local_, 0, nullptr, &event);
  if (rc != CL_SUCCESS) throw_cl_error("clEnqueueNDRangeKernel(downscale_area)", rc, __FILE__, __LINE__);
  s.record("downscale_area", event);
}

}  // namespace

std::unique_ptr<Downscale> create_downscale(ClDevice& device, const ImageDesc& input, int factor) {
  return std::make_unique<ClDownscale>(device, input, factor);
}

}  // namespace aquavis::opencl
