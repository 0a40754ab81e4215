// Semi-global matching on OpenCL (the stereo-matcher family): kernels/opencl/stereo.cl, built per
// disparity count. Each enqueue runs, in order:
//   stereo_census  both images' census planes, one work-item per 16 pixels of a row of either image
//   stereo_costs   the u8 cost volume, one work-item per 16 left pixels of a row
//   stereo_paths   once per path direction, one work-item per path line walking it (the first direction
//                  writes the 16-bit sums, the others add)
//   stereo_select  winner, uniqueness, left-right check and sub-pixel into the s16 disparity image
// On CPU devices (Tuning::sgm_sweeps) the costs run one work-item per row and the last two are instead
//   stereo_sweeps       two work-items, the forward and the backward sweep, each walking the image row by
//                       row with all of its paths and writing a sum volume of its own
//   stereo_select_rows  the selection from the two volumes' sum, one work-item per row
// PoCL 3.1 on 2 cores at 450x375 / 64: the per-line paths took 73 ms (8 dispatches), the sweeps 6-8 ms. A
// GPU would get two threads from the sweeps, so it keeps the per-line kernels ("sweeps=0" in
// AQUAVIS_OPENCL_TUNING runs those on PoCL, as the stereo_parity_opencl_gpu_path test does).
// The census, cost and sum buffers are the op's scratch; each enqueue writes every value before it reads
// it, so nothing is cleared between frames.
#include <algorithm>
#include <string>

#include "aquavis/ops/stereo_matcher.hpp"
#include "cl_device.hpp"
#include "stereo_constants.h"

namespace aquavis::opencl {
namespace {

class ClStereoMatcher final : public StereoMatcher {
 public:
  ClStereoMatcher(ClDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceImage& left, const DeviceImage& right, DeviceImage& disparity) override;

 private:
  MemHandle buffer(std::size_t bytes) const;

  ClDevice& device_;
  bool sweeps_;
  KernelHandle census_, costs_, paths_, select_;
  MemHandle census_words_, cost_volume_, sums_, backward_sums_, sweep_scratch_;
  std::size_t pixel_local_[2] = {1, 1}, segment_local_[2] = {1, 1};
  std::size_t path_local_ = 1;
};

ClStereoMatcher::ClStereoMatcher(ClDevice& device, const Spec& spec)
    : StereoMatcher(spec), device_(device), sweeps_(device.tuning().sgm_sweeps) {
  const int nd = spec.params.num_disparities;
  const std::size_t stride = round_up(std::size_t(nd), 16);  // NDV of stereo.cl
  const std::size_t pixels = std::size_t(spec.width) * std::size_t(spec.height);
  const std::size_t census_bytes = 4 * sizeof(cl_uint) * pixels, costs_bytes = stride * pixels,
                    sums_bytes = stride * sizeof(cl_ushort) * pixels;
  if (sums_bytes > device.max_allocation())
    throw Error(ErrorKind::invalid_argument, "stereo matching of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                                 " with " + std::to_string(nd) + " disparities needs " + std::to_string(sums_bytes) +
                                                 " bytes of aggregated costs, more than the largest allocation of '" +
                                                 device.info().name + "' (" + std::to_string(device.max_allocation()) +
                                                 "); use a smaller image or fewer disparities");
  const cl_program program =
      device.program("stereo", "-DAQV_SGM_ND=" + std::to_string(nd) + " -DAQV_SGM_PATHS=" + std::to_string(spec.params.paths));
  census_ = device.create_kernel(program, "stereo_census");
  costs_ = device.create_kernel(program, sweeps_ ? "stereo_costs_rows" : "stereo_costs");
  paths_ = device.create_kernel(program, sweeps_ ? "stereo_sweeps" : "stereo_paths");
  select_ = device.create_kernel(program, sweeps_ ? "stereo_select_rows" : "stereo_select");
  census_words_ = buffer(census_bytes);
  cost_volume_ = buffer(costs_bytes);
  sums_ = buffer(sums_bytes);
  if (sweeps_) {
    // SWEEP_SLOTS(w) vectors of RS = NDV + 8 ushorts per sweep (stereo.cl).
    const std::size_t vpaths = spec.params.paths == 8 ? 3 : 1;
    const std::size_t slots = 3 + 2 * vpaths * std::size_t(spec.width);
    backward_sums_ = buffer(sums_bytes);
    sweep_scratch_ = buffer(2 * slots * (stride + 8) * sizeof(cl_ushort));
  }

  pixel_local_[0] = device.tuning().pixel_local[0];
  pixel_local_[1] = device.tuning().pixel_local[1];
  fit_work_group(pixel_local_, device.max_work_group(select_.get()));
  // Segments of 16 pixels: a row has few, so work-groups of one segment per row on CPU devices.
  segment_local_[0] = device.info().software ? 1 : 16;
  segment_local_[1] = device.tuning().pixel_local[1];
  fit_work_group(segment_local_, std::min(device.max_work_group(census_.get()), device.max_work_group(costs_.get())));
  // A direction has only a few hundred lines: small work-groups on CPU devices keep every core busy.
  path_local_ = std::min<std::size_t>(device.info().software ? 4 : 64, device.max_work_group(paths_.get()));
}

MemHandle ClStereoMatcher::buffer(std::size_t bytes) const {
  cl_int err = CL_SUCCESS;
  MemHandle mem(create_buffer(device_.context(), CL_MEM_READ_WRITE, bytes, nullptr, &err));
  AQV_CL_CHECK_CODE("clCreateBuffer", err);
  return mem;
}

void ClStereoMatcher::record(Stream& stream, const DeviceImage& left, const DeviceImage& right, DeviceImage& disparity) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem l = device_.image_of(left, "stereo left image").mem();
  const cl_mem r = device_.image_of(right, "stereo right image").mem();
  const cl_mem out = device_.image_of(disparity, "stereo disparity").mem();
  const cl_mem census = census_words_.get(), costs = cost_volume_.get(), sums = sums_.get();
  const reference::SgmParams& p = params();
  const cl_int w = input_desc().width, h = input_desc().height, md = p.min_disparity;
  const std::size_t pixel_global[2] = {round_up(std::size_t(w), pixel_local_[0]), round_up(std::size_t(h), pixel_local_[1])};
  // census and costs: one work-item per 16 pixels of a row (stereo.cl).
  const std::size_t segments = (std::size_t(w) + 15) / 16;
  const std::size_t segment_global[3] = {round_up(segments, segment_local_[0]), round_up(std::size_t(h), segment_local_[1]), 2};
  const std::size_t segment_local[3] = {segment_local_[0], segment_local_[1], 1};

  set_args(census_.get(), "stereo_census", l, r, census, w, h);
  s.dispatch("stereo_census", census_.get(), 3, segment_global, segment_local);
  set_args(costs_.get(), "stereo_costs", census, costs, w, h, md, cl_uint(p.outside_cost));
  if (sweeps_) {
    const std::size_t rows = std::size_t(h), one = 1;
    s.dispatch("stereo_costs_rows", costs_.get(), 1, &rows, &one);
  } else {
    s.dispatch("stereo_costs", costs_.get(), 2, segment_global, segment_local_);
  }
  if (sweeps_) {
    const cl_mem backward = backward_sums_.get();
    set_args(paths_.get(), "stereo_sweeps", costs, l, sums, backward, sweep_scratch_.get(), w, h, cl_uint(p.p1), cl_uint(p.p2),
             cl_uint(p.p2_gradient));
    const std::size_t sweeps = 2, one = 1;
    s.dispatch("stereo_sweeps", paths_.get(), 1, &sweeps, &one);
    set_args(select_.get(), "stereo_select_rows", sums, backward, out, w, h, md, cl_uint(p.uniqueness), cl_int(p.lr_max_diff),
             cl_uint(p.subpixel ? 1 : 0));
    const std::size_t rows = std::size_t(h);
    s.dispatch("stereo_select_rows", select_.get(), 1, &rows, &one);
    return;
  }
  for (int i = 0; i < p.paths; ++i) {
    const reference::PathDirection dir = reference::path_direction(i);
    const cl_uint lines = cl_uint(dir.dy == 0 ? h : dir.dx == 0 ? w : w + h - 1);
    set_args(paths_.get(), "stereo_paths", costs, l, sums, w, h, cl_int(dir.dx), cl_int(dir.dy), lines, cl_uint(p.p1),
             cl_uint(p.p2), cl_uint(p.p2_gradient), cl_uint(i == 0 ? 0 : 1));
    const std::size_t global = round_up(lines, path_local_);
    static const char* const names[8] = {"stereo_paths_right", "stereo_paths_left", "stereo_paths_down", "stereo_paths_up",
                                         "stereo_paths_down_right", "stereo_paths_up_left", "stereo_paths_down_left",
                                         "stereo_paths_up_right"};
    s.dispatch(names[i], paths_.get(), 1, &global, &path_local_);
  }
  set_args(select_.get(), "stereo_select", sums, out, w, h, md, cl_uint(p.uniqueness), cl_int(p.lr_max_diff),
           cl_uint(p.subpixel ? 1 : 0));
  s.dispatch("stereo_select", select_.get(), 2, pixel_global, pixel_local_);
}

}  // namespace

std::unique_ptr<StereoMatcher> make(ClDevice& device, const StereoMatcher::Spec& spec) {
  return std::make_unique<ClStereoMatcher>(device, spec);
}

}  // namespace aquavis::opencl
