// Bilinear remapping (stereo rectification) on OpenCL: kernels/opencl/remap.cl, specialised per channel
// count. The maps go to two read-only buffers once, when the op is made; one dispatch, "remap_bilinear",
// one work-item per output pixel in the tuning's per-pixel work-groups. The sizes and the channels are
// checked by the family (host/src/ops/remap.cpp).
#include <string>

#include "aquavis/ops/remap.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

class ClRemap final : public Remap {
 public:
  ClRemap(ClDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;

 private:
  MemHandle upload(const void* data, std::size_t bytes, const char* what);
  ClDevice& device_;
  KernelHandle kernel_;
  MemHandle xy_, frac_;
  std::size_t local_[2] = {1, 1};
};

MemHandle ClRemap::upload(const void* data, std::size_t bytes, const char* what) {
  if (bytes > device_.max_allocation())
    throw Error(ErrorKind::invalid_argument, std::string("remap: the ") + what + " map needs " + std::to_string(bytes) +
                                                 " bytes, more than this device's largest allocation (" +
                                                 std::to_string(device_.max_allocation()) + ")");
  cl_int err = CL_SUCCESS;
  MemHandle mem(create_buffer(device_.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes, const_cast<void*>(data), &err));
  AQV_CL_CHECK_CODE("clCreateBuffer(remap map)", err);
  return mem;
}

ClRemap::ClRemap(ClDevice& device, const Spec& spec) : Remap(spec), device_(device) {
  const std::size_t pixels = output_desc().pixels();
  xy_ = upload(spec.maps.xy.data(), 2 * pixels * sizeof(std::int16_t), "xy");
  frac_ = upload(spec.maps.frac.data(), pixels * sizeof(std::uint16_t), "fractional");
  const std::string options = "-DAQV_RM_CHANNELS=" + std::to_string(input_desc().channels);
  kernel_ = device.create_kernel(device.program("remap", options), "remap_bilinear");
  local_[0] = device.tuning().pixel_local[0];
  local_[1] = device.tuning().pixel_local[1];
  fit_work_group(local_, device.max_work_group(kernel_.get()));
}

void ClRemap::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem in = device_.image_of(src, "remap input").mem();
  const cl_mem out = device_.image_of(dst, "remap output").mem();
  const cl_uint in_w = static_cast<cl_uint>(input_desc().width), in_h = static_cast<cl_uint>(input_desc().height),
                out_w = static_cast<cl_uint>(output_desc().width), out_h = static_cast<cl_uint>(output_desc().height);
  set_args(kernel_.get(), "remap_bilinear", in, xy_.get(), frac_.get(), out, in_w, in_h, out_w, out_h);
  const std::size_t global[2] = {round_up(std::size_t(out_w), local_[0]), round_up(std::size_t(out_h), local_[1])};
  s.dispatch("remap_bilinear", kernel_.get(), 2, global, local_);
}

}  // namespace

std::unique_ptr<Remap> make(ClDevice& device, const Remap::Spec& spec) { return std::make_unique<ClRemap>(device, spec); }

}  // namespace aquavis::opencl
