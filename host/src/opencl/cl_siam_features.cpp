// The Siamese tracker's crop features on OpenCL: kernels/opencl/siam_features.cl, specialised per frame
// channel count. Each enqueue records, with no host wait in between:
//   siam_write_crops  the call's crop windows (int4 each) from staging the stream keeps alive
//   siam_cells        CPU devices (tuning vec > 1): a work-item per cell of a crop (its 8 columns as
//                     int8 lanes), work-groups of two rows of cells so that every core gets groups
//   siam_cells_wg     GPUs (vec = 1): an 8 x 8 work-group per cell, a work-item per sample
// The fill colour and the sizes are kernel arguments. The frame is read as the backend stores images:
// tightly packed 8-bit rows.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "aquavis/ops/siam_features.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

class ClSiamFeatures final : public SiamFeatures {
 public:
  ClSiamFeatures(ClDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
              reference::siam::FillColour fill, DeviceTensor& out) override;

 private:
  ClDevice& device_;
  bool per_sample_ = false;
  KernelHandle kernel_;
  std::size_t local_[3] = {1, 1, 1};
  MemHandle crops_;
  std::shared_ptr<std::vector<cl_int>> staging_;
};

ClSiamFeatures::ClSiamFeatures(ClDevice& device, const Spec& spec) : SiamFeatures(spec), device_(device) {
  const ImageDesc& frame = spec.frame;
  const int cells = spec.cells, max_crops = spec.max_crops;
  per_sample_ = device.tuning().vec == 1;
  const std::string options = "-DAQV_SIAM_FRAME_CHANNELS=" + std::to_string(frame.channels);
  kernel_ = device.create_kernel(device.program("siam_features", options), per_sample_ ? "siam_cells_wg" : "siam_cells");
  const std::size_t max_local = device.max_work_group(kernel_.get());
  if (per_sample_) {
    local_[0] = std::min<std::size_t>(AQV_SIAM_CELL, max_local);
    local_[1] = std::max<std::size_t>(1, std::min<std::size_t>(AQV_SIAM_CELL, max_local / local_[0]));
  } else {
    local_[0] = std::min<std::size_t>(std::size_t(cells), max_local);
    local_[1] = std::max<std::size_t>(1, std::min<std::size_t>(2, max_local / local_[0]));
  }
  cl_int err = CL_SUCCESS;
  crops_ = MemHandle(
      create_buffer(device.context(), CL_MEM_READ_ONLY, std::size_t(max_crops) * 4 * sizeof(cl_int), nullptr, &err));
  AQV_CL_CHECK_CODE("clCreateBuffer(siam crops)", err);
}

void ClSiamFeatures::record(Stream& stream, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
                            reference::siam::FillColour fill, DeviceTensor& out) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem frame_mem = device_.image_of(frame, "siam frame").mem();
  const cl_mem out_mem = device_.tensor_of(out, "siam features output").mem();

  if (!staging_ || staging_.use_count() > 1) staging_ = std::make_shared<std::vector<cl_int>>(std::size_t(max_crops()) * 4);
  for (std::size_t i = 0; i < crops.size(); ++i) {
    const reference::siam::CropWindow& c = crops[i];
    cl_int* word = staging_->data() + 4 * i;
    word[0] = c.x0;
    word[1] = c.y0;
    word[2] = c.step_x;
    word[3] = c.step_y;
  }
  cl_event event = nullptr;
  AQV_CL_CHECK(clEnqueueWriteBuffer(s.queue(), crops_.get(), CL_FALSE, 0, crops.size() * 4 * sizeof(cl_int), staging_->data(), 0,
                                    nullptr, &event));
  s.record("siam_write_crops", event);
  s.keep_alive(staging_);

  const cl_mem crops_mem = crops_.get();
  const cl_int width = frame_desc().width, height = frame_desc().height;
  const cl_uint count = static_cast<cl_uint>(crops.size()), cells_u = static_cast<cl_uint>(cells());
  const bool colour = frame_desc().channels == 3;
  const cl_int fill_b = fill[0], fill_g = colour ? fill[1] : 0, fill_r = colour ? fill[2] : 0;
  const char* name = per_sample_ ? "siam_cells_wg" : "siam_cells";
  set_args(kernel_.get(), name, frame_mem, width, height, crops_mem, count, fill_b, fill_g, fill_r, cells_u, out_mem);
  const std::size_t c = std::size_t(cells());
  const std::size_t global[3] = {per_sample_ ? c * local_[0] : round_up(c, local_[0]),
                                 per_sample_ ? c * local_[1] : round_up(c, local_[1]), crops.size()};
  s.dispatch(name, kernel_.get(), 3, global, local_);
}

}  // namespace

std::unique_ptr<SiamFeatures> make(ClDevice& device, const SiamFeatures::Spec& spec) {
  return std::make_unique<ClSiamFeatures>(device, spec);
}

}  // namespace aquavis::opencl
