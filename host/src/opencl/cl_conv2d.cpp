// Grouped 2-D convolution on OpenCL: kernels/opencl/conv2d.cl, one dispatch per enqueue. The kernel
// side, stride, padding, activation and residual are build options (fixed loop bounds, one program per
// layer shape); sizes are arguments.
// - "conv2d_pointwise" (1x1, stride 1, no padding: the bulk of NanoTrack's multiply-adds): a matrix
//   product per map over the flat plane; a work-item takes unroll vectors of consecutive positions for
//   kPointwiseOuts output channels, so that each input vector loaded feeds all of their sums.
// - "conv2d_rows" (everything else: the stem, depthwise 3x3 / 5x5, strided and padded layers): a
//   work-item takes a vector of consecutive outputs of a few output rows for kRowOuts output channels of
//   one group (1 for depthwise layers), loading each input row's tap vectors once for all the output
//   rows that use them: one vector load per tap inside the row; work-items at a border (padding, a row's
//   last block) stage each input row's span in private memory, zeros outside, in rolled loops.
// CPU devices such as PoCL (tuning vec > 1) run a work-group as a loop on one core: vectors of
// tuning.vec lanes (fewer for narrow outputs), work-groups of about kGroupTerms vector multiply-adds.
// GPUs (vec = 1) get one output position per work-item in the tuning's per-pixel work-groups.
// Plans and tensor shapes are checked by the family (host/src/ops/conv2d.cpp).
#include <algorithm>
#include <limits>
#include <string>

#include "aquavis/ops/conv2d.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {
namespace {

// Output channels per pointwise work-item: 4 channels x unroll 4 vectors = 16 accumulators, each input
// vector feeding 4 of them (as kFlatKernels in cl_xcorr.cpp).
constexpr int kPointwiseOuts = 4;
// Output channels per work-item of the other dense / grouped layers (depthwise: 1), and output rows:
// about kRowAccumulators vectors of sums (4 channels x 4 rows; depthwise 1 x 8), so that each input row
// loaded feeds up to k output rows. On PoCL (2 AVX-512 cores, shared, best of 60) against one row per
// work-item: depthwise 72 x 3x3 over 64x64 0.42 -> 0.17 ms, the 3 -> 16 3x3 stride-2 stem over 255x255
// 0.35 -> 0.21 ms (8 rows for the stem were no faster; the machine was loaded, so these are rough).
constexpr int kRowOuts = 4;
constexpr int kRowAccumulators = 16;
// CPU path: work-items per work-group up to about this many vector terms (a group has a fixed cost).
constexpr std::size_t kGroupTerms = 8192;

class ClConv2d final : public Conv2d {
 public:
  ClConv2d(ClDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias,
              DeviceTensor& out, const DeviceTensor* residual) override;

 private:
  void plan_local(const std::size_t (&extent)[3], std::size_t item_terms, std::size_t max_local);

  ClDevice& device_;
  bool pointwise_ = false;
  const char* name_ = nullptr;
  KernelHandle kernel_;
  std::size_t global_[3] = {1, 1, 1}, local_[3] = {1, 1, 1};
  cl_uint out_blocks_ = 0;  // work-items' channel blocks per group
  cl_uint x_blocks_ = 0;    // pointwise: blocks per plane; rows: vectors per output row
  cl_uint y_blocks_ = 0;    // rows: blocks of output rows
  cl_uint items_ = 0;       // count x groups x out_blocks
};

std::string str(long long v) { return std::to_string(v); }

ClConv2d::ClConv2d(ClDevice& device, const Spec& spec) : Conv2d(spec), device_(device) {
  const reference::Conv2dPlan& p = plan();
  const Tuning& t = device.tuning();
  const reference::TensorShape is = p.input_shape(), os = p.output_shape();
  // The kernels index planes and maps with 32-bit sizes.
  constexpr long long kMax = std::numeric_limits<cl_uint>::max() / 2;
  if (is.elements() > kMax || os.elements() > kMax)
    throw Error(ErrorKind::invalid_argument, "conv2d of input " + to_string(is) + " -> " + to_string(os) +
                                                 " on OpenCL: more than " + str(kMax) + " elements per tensor");
  const int per_group_in = p.in_channels / p.groups, per_group_out = p.out_channels / p.groups;
  pointwise_ = p.kernel == 1 && p.stride == 1 && p.pad == 0;
  name_ = pointwise_ ? "conv2d_pointwise" : "conv2d_rows";
  const std::size_t plane = std::size_t(os.height) * std::size_t(os.width);
  int vec = 1, unroll = 1, outs = 1, rows = 1;
  if (pointwise_) {
    vec = t.vec;
    unroll = t.unroll;
    // No more vectors than the plane needs (a 4x4 map: one vector); a block stays within the tensor slack.
    while (unroll > 1 && std::size_t(vec * unroll / 2) >= plane) unroll /= 2;
    while (std::size_t(vec * unroll) > kTensorSlack / 2) unroll > 1 ? unroll /= 2 : vec /= 2;
    outs = std::min(kPointwiseOuts, per_group_out);
  } else {
    // Vectors no wider than the output row (a depthwise 8x8 layer: 8 lanes, not 16 with 8 dropped).
    vec = int(std::min<std::size_t>(std::size_t(t.vec), floor_pow2(std::size_t(os.width))));
    outs = std::min(kRowOuts, per_group_out);
    rows = std::min(std::clamp(kRowAccumulators / outs, 1, 8), p.out_height());
  }
  out_blocks_ = cl_uint((per_group_out + outs - 1) / outs);
  items_ = cl_uint(os.count) * cl_uint(p.groups) * out_blocks_;
  const std::string options = "-DAQV_VEC=" + str(vec) + " -DAQV_UNROLL=" + str(unroll) + " -DAQV_OUTS=" + str(outs) +
                              " -DAQV_ROWS=" + str(rows) + " -DAQV_K=" + str(p.kernel) + " -DAQV_S=" + str(p.stride) +
                              " -DAQV_P=" + str(p.pad) +
                              " -DAQV_ACT=" + str(int(p.activation)) + " -DAQV_RESIDUAL=" + str(p.residual ? 1 : 0);
  kernel_ = device.create_kernel(device.program("conv2d", options), name_);
  const std::size_t max_local = device.max_work_group(kernel_.get());
  if (pointwise_) {
    const std::size_t block = std::size_t(vec * unroll);
    x_blocks_ = cl_uint((plane + block - 1) / block);
    plan_local({x_blocks_, items_, 1}, std::size_t(per_group_in) * std::size_t(outs * unroll), max_local);
  } else {
    x_blocks_ = cl_uint((std::size_t(os.width) + std::size_t(vec) - 1) / std::size_t(vec));
    y_blocks_ = cl_uint((os.height + rows - 1) / rows);
    plan_local({x_blocks_, y_blocks_, items_}, std::size_t(per_group_in * p.kernel * p.kernel * outs * rows), max_local);
  }
}

void ClConv2d::plan_local(const std::size_t (&extent)[3], std::size_t item_terms, std::size_t max_local) {
  const Tuning& t = device_.tuning();
  if (t.vec == 1) {
    // GPU: the per-pixel work-group, shrunk to the extents (a 1x1 map needs no 64 columns).
    std::size_t local[2] = {t.pixel_local[0], t.pixel_local[1]};
    while (local[0] > 1 && local[0] / 2 >= extent[0]) local[0] /= 2;
    while (local[1] > 1 && local[1] / 2 >= extent[1]) local[1] /= 2;
    fit_work_group(local, max_local);
    local_[0] = local[0];
    local_[1] = local[1];
    local_[2] = 1;
  } else {
    // CPU: about kGroupTerms vector terms per group, never fewer groups than twice the cores where there
    // are enough work-items (as in cl_xcorr.cpp).
    const std::size_t items = extent[0] * extent[1] * extent[2];
    const std::size_t min_groups = 2 * std::max<std::size_t>(1, device_.info().compute_units);
    std::size_t group = std::max<std::size_t>(1, kGroupTerms / std::max<std::size_t>(1, item_terms));
    group = std::min({group, std::max<std::size_t>(1, items / min_groups), max_local});
    local_[0] = std::min(extent[0], group);
    local_[1] = std::max<std::size_t>(1, std::min(extent[1], group / local_[0]));
    local_[2] = std::max<std::size_t>(1, std::min(extent[2], group / (local_[0] * local_[1])));
  }
  for (int d = 0; d < 3; ++d) global_[d] = round_up(extent[d], local_[d]);
}

void ClConv2d::record(Stream& stream, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias,
                      DeviceTensor& out, const DeviceTensor* residual) {
  const reference::Conv2dPlan& p = plan();
  ClStream& s = device_.stream_of(stream);
  const cl_mem in = device_.tensor_of(input, "conv2d input").mem();
  const cl_mem w = device_.tensor_of(weights, "conv2d weights").mem();
  const cl_mem b = device_.tensor_of(bias, "conv2d bias").mem();
  const cl_mem o = device_.tensor_of(out, "conv2d output").mem();
  // Without a residual the kernel reads none: any buffer of the call fills the argument.
  const cl_mem r = residual ? device_.tensor_of(*residual, "conv2d residual").mem() : in;
  const cl_uint in_channels = cl_uint(p.in_channels), out_channels = cl_uint(p.out_channels), groups = cl_uint(p.groups),
                per_group_in = cl_uint(p.in_channels / p.groups), per_group_out = cl_uint(p.out_channels / p.groups);
  const cl_kernel kernel = kernel_.get();
  if (pointwise_) {
    const cl_uint plane = cl_uint(p.out_height()) * cl_uint(p.out_width());
    set_args(kernel, name_, in, w, b, r, o, in_channels, out_channels, groups, per_group_in, per_group_out, out_blocks_,
             plane, x_blocks_, items_);
    s.dispatch(name_, kernel, 2, global_, local_);
  } else {
    set_args(kernel, name_, in, w, b, r, o, in_channels, out_channels, groups, per_group_in, per_group_out, out_blocks_,
             cl_uint(p.in_height), cl_uint(p.in_width), cl_uint(p.out_height()), cl_uint(p.out_width()), x_blocks_, y_blocks_,
             items_);
    s.dispatch(name_, kernel, 3, global_, local_);
  }
}

}  // namespace

std::unique_ptr<Conv2d> make(ClDevice& device, const Conv2d::Spec& spec) { return std::make_unique<ClConv2d>(device, spec); }

}  // namespace aquavis::opencl
