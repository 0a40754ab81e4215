// Background models (GMM / GBM moving-target detection) on OpenCL: kernels/opencl/background.cl,
// specialised per model (method, K, C, lanes), the per-frame constants from reference::background_constants.
//
// The state lives on the device in the reference's planes (weight [k][i], variance [k][i], mean [k][c][i],
// i = y * w + x), three buffers filled at creation as reference::make_background_state fills a new
// model; frames never copy it back. On the device the planes are `stride_` floats apart, not n: n rounded
// up to 1024 plus one cache line, so that plane p starts p lines past a 4 KiB boundary. Unpadded, the
// planes of 640x480 (and any multiple of 4 KiB) fall into one L1 set, and a work-item's 12 (grey) or 20
// (colour, K = 4) lines evict each other between its loads and its stores (PoCL, 640x480, one thread:
// grey 0.95 -> 0.87 ms, colour 1.69 -> 1.38 ms). State reads and writes are rect copies. Each enqueue is one dispatch, "background_update": a work-item
// updates AQV_VEC adjacent pixels (1 on GPUs; the device's vector width on CPU devices such as PoCL,
// which run a work-group as a loop on one core) from the 8-bit frame and writes the 8-bit mask. Frames are counted here, as in the CPU backend: only frames learned
// with alpha > 0 count, and frame n + 1 takes the constants of frame number frames + 1.
#include <algorithm>
#include <climits>
#include <memory>
#include <string>
#include <vector>

#include "aquavis/ops/background_model.hpp"
#include "aquavis/reference/background.hpp"
#include "background_constants.h"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

class ClBackgroundModel final : public BackgroundModel {
 public:
  ClBackgroundModel(ClDevice& device, const Spec& spec);
  void enqueue_read_state(Stream& stream, reference::BackgroundState& state) override;
  long long frames_learned() const override { return frames_; }
  void restart_learning() override { frames_ = 0; }

 protected:
  void record(Stream& stream, const DeviceImage& frame, DeviceImage& mask) override;
  void record_write_state(Stream& stream, const reference::BackgroundState& state) override;
  void apply_learning_rate(float) override {}  // the next record() reads params()

 private:
  std::size_t plane_bytes() const { return stride_ * sizeof(float); }
  MemHandle buffer(std::size_t bytes);

  ClDevice& device_;
  std::size_t pixels_ = 0;
  std::size_t stride_ = 0;  // floats from one state plane to the next on the device
  long long frames_ = 0;
  int vec_ = 1;
  std::size_t local_ = 64;
  KernelHandle kernel_;
  MemHandle weight_, variance_, mean_;
};

ClBackgroundModel::ClBackgroundModel(ClDevice& device, const Spec& spec) : BackgroundModel(spec), device_(device) {
  const ImageDesc& frame = frame_desc();
  const bool gmm = params().method == BackgroundMethod::gmm;
  pixels_ = frame.pixels();
  stride_ = round_up(pixels_, 1024) + 16;
  const std::size_t mean_floats = std::size_t(components()) * std::size_t(frame.channels) * stride_;
  if (mean_floats > std::size_t(INT_MAX) || mean_floats * sizeof(float) > device.max_allocation())
    throw Error(ErrorKind::invalid_argument, "background model of " + to_string(frame) + " needs " +
                                                 std::to_string(mean_floats * sizeof(float)) +
                                                 " bytes of means, more than the largest allocation of '" +
                                                 device.info().name + "' (" + std::to_string(device.max_allocation()) + ")");

  // Lanes per work-item: the tuning's (AQUAVIS_OPENCL_TUNING vec= overrides): the device's float vector
  // width on CPU devices (16 on AVX-512 PoCL; 640x480 K = 4, one thread: grey 0.77 ms vs 1.04 with 8,
  // colour level; background.cl's top comment), one pixel per work-item on GPUs.
  vec_ = device.tuning().vec;
  const std::string options = "-DAQV_BG_METHOD=" + std::to_string(gmm ? AQV_BG_METHOD_GMM : AQV_BG_METHOD_GBM) +
                              " -DAQV_BG_COMPONENTS=" + std::to_string(components()) +
                              " -DAQV_BG_CHANNELS=" + std::to_string(frame.channels) + " -DAQV_VEC=" + std::to_string(vec_) +
                              " -DAQV_BG_SHADOWS=" + std::to_string(params().shadows ? 1 : 0);
  kernel_ = device.create_kernel(device.program("background", options), "background_update");
  const Tuning& t = device.tuning();
  local_ = std::max<std::size_t>(1, std::min(t.pixel_local[0] * t.pixel_local[1], device.max_work_group(kernel_.get())));

  const std::size_t planes = std::size_t(components());
  weight_ = buffer(planes * plane_bytes());
  variance_ = buffer(planes * plane_bytes());
  mean_ = buffer(planes * std::size_t(frame.channels) * plane_bytes());
  // Filled now as reference::make_background_state fills a new model (weights and means 0, every
  // variance var0, so that free components sort last), on a queue of its own: ready on any stream.
  cl_int err = CL_SUCCESS;
  QueueHandle queue(clCreateCommandQueue(device.context(), device.device_id(), 0, &err));
  AQV_CL_CHECK_CODE("clCreateCommandQueue", err);
  const float zero = 0.0f, var0 = reference::background_constants(params(), frame.channels, 1).var0;
  AQV_CL_CHECK(clEnqueueFillBuffer(queue.get(), weight_.get(), &zero, sizeof zero, 0, planes * plane_bytes(), 0, nullptr, nullptr));
  AQV_CL_CHECK(clEnqueueFillBuffer(queue.get(), variance_.get(), &var0, sizeof var0, 0, planes * plane_bytes(), 0, nullptr, nullptr));
  AQV_CL_CHECK(clEnqueueFillBuffer(queue.get(), mean_.get(), &zero, sizeof zero, 0,
                                   planes * std::size_t(frame.channels) * plane_bytes(), 0, nullptr, nullptr));
  AQV_CL_CHECK(clFinish(queue.get()));
}

MemHandle ClBackgroundModel::buffer(std::size_t bytes) {
  cl_int err = CL_SUCCESS;
  MemHandle mem(create_buffer(device_.context(), CL_MEM_READ_WRITE, bytes, nullptr, &err));
  AQV_CL_CHECK_CODE("clCreateBuffer", err);
  return mem;
}

void ClBackgroundModel::record(Stream& stream, const DeviceImage& frame, DeviceImage& mask) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem in = device_.image_of(frame, "background frame").mem();
  const cl_mem out = device_.image_of(mask, "background mask").mem();
  const reference::BackgroundConstants k = reference::background_constants(params(), frame_desc().channels, frames_ + 1);
  const cl_uint n = static_cast<cl_uint>(pixels_);
  const cl_uint stride = static_cast<cl_uint>(stride_);
  set_args(kernel_.get(), "background_update", in, out, weight_.get(), variance_.get(), mean_.get(), n, stride, k.alpha,
           k.match2, k.ratio, k.var0, k.var_min, k.weight0, k.foreground_factor, k.shadow_tau, cl_uint(k.shadow_label));
  const std::size_t items = (pixels_ + std::size_t(vec_) - 1) / std::size_t(vec_);
  const std::size_t global = round_up(items, local_);
  s.dispatch("background_update", kernel_.get(), 1, &global, &local_);
  if (k.alpha > 0.0f) ++frames_;
}

void ClBackgroundModel::enqueue_read_state(Stream& stream, reference::BackgroundState& state) {
  ClStream& s = device_.stream_of(stream);
  reference::shape_background_state(state, frame_desc(), components(), frames_);
  auto read = [&](const char* step, const MemHandle& mem, std::vector<float>& dst) {
    cl_event event = nullptr;
    const std::size_t origin[3] = {0, 0, 0}, region[3] = {pixels_ * sizeof(float), dst.size() / pixels_, 1};
    AQV_CL_CHECK(clEnqueueReadBufferRect(s.queue(), mem.get(), CL_FALSE, origin, origin, region, plane_bytes(), 0,
                                         pixels_ * sizeof(float), 0, dst.data(), 0, nullptr, &event));
    s.record(step, event);
  };
  read("background_read_weight", weight_, state.weight);
  read("background_read_variance", variance_, state.variance);
  read("background_read_mean", mean_, state.mean);
}

void ClBackgroundModel::record_write_state(Stream& stream, const reference::BackgroundState& state) {
  ClStream& s = device_.stream_of(stream);
  // Copied now into staging memory the stream keeps until the writes complete: the caller may reuse `state`.
  auto write = [&](const char* step, const MemHandle& mem, const std::vector<float>& src) {
    auto staging = std::make_shared<std::vector<float>>(src);
    cl_event event = nullptr;
    const std::size_t origin[3] = {0, 0, 0}, region[3] = {pixels_ * sizeof(float), staging->size() / pixels_, 1};
    AQV_CL_CHECK(clEnqueueWriteBufferRect(s.queue(), mem.get(), CL_FALSE, origin, origin, region, plane_bytes(), 0,
                                          pixels_ * sizeof(float), 0, staging->data(), 0, nullptr, &event));
    s.record(step, event);
    s.keep_alive(std::move(staging));
  };
  write("background_write_weight", weight_, state.weight);
  write("background_write_variance", variance_, state.variance);
  write("background_write_mean", mean_, state.mean);
  frames_ = state.frames;
}

}  // namespace

std::unique_ptr<BackgroundModel> make(ClDevice& device, const BackgroundModel::Spec& spec) {
  return std::make_unique<ClBackgroundModel>(device, spec);
}

}  // namespace aquavis::opencl
