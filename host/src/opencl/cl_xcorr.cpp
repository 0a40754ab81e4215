// Batched cross-correlation on OpenCL: kernels/opencl/xcorr.cl, one dispatch per enqueue.
// - CPU devices such as PoCL (tuning vec > 1), which run a work-group as a loop on one core:
//   "xcorr_flat_up" / "xcorr_flat_dw", a work-item computes unroll vectors of consecutive outputs of a
//   plane on the search map's row pitch (broadcast weight x vector load terms) for kFlatKernels
//   up-channel kernels at once (each load feeding all of them) or one depthwise plane.
// - GPUs (vec = 1, e.g. AQUAVIS_OPENCL_TUNING=vec=1,...): "xcorr_tiled", a tile x tile work-group per
//   output tile, the search tile and the template kernels staged in local memory per channel; up-channel
//   groups take kTiledPlanes kernels at once so that each search tile serves all of them.
// Plans and tensor shapes are checked by the family (host/src/ops/cross_correlation.cpp).
#include <algorithm>
#include <string>

#include "aquavis/ops/cross_correlation.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

// Kernels per up-channel work-group in the GPU path: each search tile load then feeds 4 accumulators.
constexpr int kTiledPlanes = 4;
// Up-channel kernels per work-item in the CPU path: 4 kernels x unroll 4 vectors = 16 accumulators, each
// search vector loaded feeding 4 of them. On PoCL (2 AVX-512 cores) this took the 256-channel x 10
// kernel case from 0.51 to 0.18 ms and the tracker's 12 x 30, 16 x 16 over 32 x 32 from 1.8 to 0.52 ms
// against one kernel per work-item; 8 x 2, 6 x 3 and 4 x 6 were no faster.
constexpr int kFlatKernels = 4;
// CPU path: work-items per work-group up to about this many vector terms (a group has a fixed cost).
constexpr std::size_t kGroupTerms = 8192;

enum class Shape { flat, tiled };

class ClXCorr final : public CrossCorrelation {
 public:
  ClXCorr(ClDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) override;

 private:
  void plan_tiled(std::size_t max_local);
  // CPU path: extent0 x extent1 work-items of item_terms vector terms each.
  void plan_groups(std::size_t extent0, std::size_t extent1, std::size_t item_terms, std::size_t max_local);

  ClDevice& device_;
  Shape shape_ = Shape::flat;
  std::string name_;
  KernelHandle kernel_;
  std::size_t global_[3] = {1, 1, 1}, local_[3] = {1, 1, 1};
  std::size_t tile_bytes_ = 0, weight_bytes_ = 0;  // tiled: local memory arguments
  cl_uint blocks_ = 0;        // flat: wide blocks per plane
  cl_uint plane_groups_ = 0;  // plane groups per map
};

ClXCorr::ClXCorr(ClDevice& device, const Spec& spec) : CrossCorrelation(spec), device_(device) {
  const Tuning& t = device.tuning();
  const bool up = plan().mode == reference::XCorrMode::up_channel;
  const reference::TensorShape os = plan().output_shape();
  const std::size_t vec = std::size_t(t.vec), unroll = std::size_t(t.unroll);
  shape_ = t.vec == 1 ? Shape::tiled : Shape::flat;
  name_ = shape_ == Shape::tiled ? "xcorr_tiled" : up ? "xcorr_flat_up" : "xcorr_flat_dw";
  const std::string options = "-DAQV_VEC=" + std::to_string(t.vec) + " -DAQV_XCORR_UNROLL=" + std::to_string(t.unroll) +
                              " -DAQV_XCORR_KERNELS=" + std::to_string(kFlatKernels) +
                              " -DAQV_XCORR_PLANES=" + std::to_string(kTiledPlanes);
  kernel_ = device.create_kernel(device.program("xcorr", options), name_.c_str());
  const std::size_t max_local = device.max_work_group(kernel_.get());
  const std::size_t kernel_cells = std::size_t(plan().template_height) * std::size_t(plan().template_width);
  if (shape_ == Shape::tiled) {
    plan_tiled(max_local);
    return;
  }
  const std::size_t block = vec * unroll, per_item = up ? kFlatKernels : 1;
  const std::size_t wide = std::size_t(os.height - 1) * std::size_t(plan().search_width) + std::size_t(os.width);
  blocks_ = static_cast<cl_uint>((wide + block - 1) / block);
  plane_groups_ = static_cast<cl_uint>((std::size_t(os.channels) + per_item - 1) / per_item);
  plan_groups(blocks_, std::size_t(os.count) * plane_groups_,
              std::size_t(up ? plan().channels : 1) * kernel_cells * per_item * unroll, max_local);
}

void ClXCorr::plan_tiled(std::size_t max_local) {
  const reference::TensorShape os = plan().output_shape();
  const bool up = plan().mode == reference::XCorrMode::up_channel;
  // Tiles no larger than the output, within the kernel's work-group limit and the local memory.
  std::size_t tx = std::size_t(device_.tuning().tile), ty = tx;
  while (tx > 1 && tx / 2 >= std::size_t(os.width)) tx /= 2;
  while (ty > 1 && ty / 2 >= std::size_t(os.height)) ty /= 2;
  const auto local_mem = device_value<cl_ulong>(device_.device_id(), CL_DEVICE_LOCAL_MEM_SIZE);
  const std::size_t per_group = up ? kTiledPlanes : 1;
  weight_bytes_ = per_group * std::size_t(plan().template_height * plan().template_width) * sizeof(float);
  auto tile_bytes = [&] {
    return (tx + std::size_t(plan().template_width) - 1) * (ty + std::size_t(plan().template_height) - 1) * sizeof(float);
  };
  while (tx * ty > max_local || tile_bytes() + weight_bytes_ > local_mem) {
    if (tx == 1 && ty == 1)
      throw Error(ErrorKind::invalid_argument, "cross-correlation of a " + std::to_string(plan().template_width) + "x" +
                                                   std::to_string(plan().template_height) +
                                                   " template does not fit the local memory of '" + device_.info().name + "'");
    if (tx >= ty) tx /= 2;
    else ty /= 2;
  }
  tile_bytes_ = tile_bytes();
  plane_groups_ = static_cast<cl_uint>((std::size_t(os.channels) + per_group - 1) / per_group);
  local_[0] = tx;
  local_[1] = ty;
  global_[0] = round_up(std::size_t(os.width), tx);
  global_[1] = round_up(std::size_t(os.height), ty);
  global_[2] = std::size_t(os.count) * plane_groups_;
}

void ClXCorr::plan_groups(std::size_t extent0, std::size_t extent1, std::size_t item_terms, std::size_t max_local) {
  // Never fewer groups than twice the cores, where there are enough work-items.
  const std::size_t items = extent0 * extent1;
  const std::size_t min_groups = 2 * std::max<std::size_t>(1, device_.info().compute_units);
  std::size_t group = std::max<std::size_t>(1, kGroupTerms / std::max<std::size_t>(1, item_terms));
  group = std::min({group, std::max<std::size_t>(1, items / min_groups), max_local});
  local_[0] = std::min(extent0, group);
  local_[1] = std::max<std::size_t>(1, std::min(extent1, group / local_[0]));
  global_[0] = round_up(extent0, local_[0]);
  global_[1] = round_up(extent1, local_[1]);
}

void ClXCorr::record(Stream& stream, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem t = device_.tensor_of(templ, "cross-correlation template").mem();
  const cl_mem sm = device_.tensor_of(search, "cross-correlation search map").mem();
  const cl_mem o = device_.tensor_of(out, "cross-correlation output").mem();
  const reference::TensorShape ts = plan().template_shape(), os = plan().output_shape();
  const cl_uint channels = static_cast<cl_uint>(plan().channels), planes = static_cast<cl_uint>(os.channels),
                maps = static_cast<cl_uint>(os.count), th = static_cast<cl_uint>(plan().template_height),
                tw = static_cast<cl_uint>(plan().template_width), sh = static_cast<cl_uint>(plan().search_height),
                sw = static_cast<cl_uint>(plan().search_width), oh = static_cast<cl_uint>(os.height),
                ow = static_cast<cl_uint>(os.width),
                templ_map = plan().shared_template ? 0u : static_cast<cl_uint>(ts.channels * th * tw),
                up = plan().mode == reference::XCorrMode::up_channel ? 1u : 0u;
  const char* name = name_.c_str();
  const cl_kernel kernel = kernel_.get();
  cl_uint dims = 2;
  if (shape_ == Shape::tiled) {
    set_args(kernel, name, t, sm, o);
    AQV_CL_CHECK(clSetKernelArg(kernel, 3, tile_bytes_, nullptr));  // local memory: size only
    AQV_CL_CHECK(clSetKernelArg(kernel, 4, weight_bytes_, nullptr));
    const cl_uint rest[] = {channels, planes, th, tw, sh, sw, oh, ow, templ_map, up, plane_groups_};
    for (cl_uint i = 0; i < cl_uint(std::size(rest)); ++i)
      AQV_CL_CHECK(clSetKernelArg(kernel, 5 + i, sizeof(cl_uint), &rest[i]));
    dims = 3;
  } else {
    set_args(kernel, name, t, sm, o, channels, planes, maps, th, tw, sh, sw, oh, ow, templ_map, blocks_, plane_groups_);
  }
  s.dispatch(name, kernel, dims, global_, local_);
}

}  // namespace

std::unique_ptr<CrossCorrelation> make(ClDevice& device, const CrossCorrelation::Spec& spec) {
  return std::make_unique<ClXCorr>(device, spec);
}

}  // namespace aquavis::opencl
