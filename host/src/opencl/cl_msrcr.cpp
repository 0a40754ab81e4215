// MSRCR on OpenCL: kernels/opencl/msrcr.cl, specialised per plan, all constants from reference::plan_msrcr.
//
// Step by step, all planes of one step in one dispatch (C channels x S scales = P planes; float planes
// have rows padded to a multiple of the lane count, the padding holding 1.0f):
//   msrcr_load     input bytes -> C float planes I = pixel + 1
//   box_columns    every box pass along the columns of every plane: a work-item owns a few adjacent
//                  columns and runs the passes down them one after the other (ping-pong buffers)
//   box_rows       the same along the rows: on CPU devices the last column pass wrote its output
//                  transposed and the last row pass transposes back; on GPUs box_transpose (a tiled
//                  local-memory transpose) runs before and after instead
//   msrcr_combine  retinex values v [c][y][x]
//   balance mode:  msrcr_histogram_clear (clEnqueueFillBuffer), msrcr_histogram (global atomics on GPUs,
//                  per-thread partial histograms on CPUs), msrcr_bounds (one work-group per channel,
//                  chunked prefix sum), msrcr_output; gain_offset mode: msrcr_output only.
#include <algorithm>
#include <climits>
#include <string>

#include "aquavis/ops/msrcr.hpp"
#include "aquavis/reference/msrcr.hpp"
#include "cl_device.hpp"
#include "msrcr_constants.h"

namespace aquavis::opencl {
namespace {

cl_int as_int(std::size_t v) { return static_cast<cl_int>(v); }

class ClMsrcr final : public Msrcr {
 public:
  ClMsrcr(ClDevice& device, const Spec& spec);
  void enqueue_read_intermediates(Stream& stream, std::vector<float>& blurred, std::vector<float>& retinex,
                                  std::vector<std::uint32_t>& bounds) override;
  ImageDesc input_desc() const override { return plan_.input_desc(); }
  ImageDesc output_desc() const override { return plan_.output_desc(); }

 protected:
  void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;

 private:
  MemHandle buffer(std::size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE, const void* data = nullptr);
  void dispatch_pixels(ClStream& stream, cl_kernel kernel, const char* step);  // one work-item per lane group

  ClDevice& device_;
  reference::MsrcrPlan plan_;
  Tuning tuning_;
  bool balance_ = true;
  std::size_t cols_p_ = 0, rows_p_ = 0;  // padded row lengths of the plane and of its transpose
  std::size_t plane_ = 0;                // float plane stride of the blur buffers
  std::size_t rplane_ = 0;               // float plane stride of the retinex buffer (cols_p_ * height)
  std::size_t hist_copies_ = 1;
  KernelHandle k_load_, k_box_, k_transpose_, k_combine_, k_histogram_, k_bounds_, k_output_;
  MemHandle tables_, radii_, weights_, intensity_, ping0_, ping1_, half_, blurred_, retinex_, histogram_, bounds_,
      balance_div_;
};

ClMsrcr::ClMsrcr(ClDevice& device, const Spec& spec)
    : device_(device), plan_(reference::plan_msrcr(spec.params, spec.input.width, spec.input.height, spec.input.channels)),
      tuning_(device.tuning()) {
  const ImageDesc& input = spec.input;
  balance_ = plan_.params.output == MsrcrOutput::balance;
  const int S = plan_.scales(), C = plan_.out_channels, P = plan_.params.box_passes;
  if (S < 1 || S > AQV_MSRCR_MAX_SCALES)
    throw Error(ErrorKind::invalid_argument, "MSRCR on OpenCL takes 1.." + std::to_string(AQV_MSRCR_MAX_SCALES) +
                                                 " scales, got " + std::to_string(S));
  for (const auto& passes : plan_.passes)
    if (int(passes.size()) != P) throw Error(ErrorKind::invalid_argument, "MSRCR plan has scales with different pass counts");

  const std::size_t w = std::size_t(plan_.width), h = std::size_t(plan_.height), vec = std::size_t(tuning_.vec);
  cols_p_ = round_up(w, vec);
  rows_p_ = round_up(h, vec);
  plane_ = round_up(std::max(cols_p_ * h, rows_p_ * w), cols_p_);  // a multiple of the row, for rect reads
  rplane_ = cols_p_ * h;
  hist_copies_ = tuning_.hist_parts > 0 ? std::size_t(tuning_.hist_parts) : 1;
  const std::size_t planes = std::size_t(plan_.planes());
  const std::size_t scratch_bytes = planes * plane_ * sizeof(float);
  if (plane_ > std::size_t(INT_MAX) || scratch_bytes > device.max_allocation())
    throw Error(ErrorKind::invalid_argument, "MSRCR on " + to_string(input) + " needs " + std::to_string(scratch_bytes) +
                                                 " bytes per scratch buffer, more than the largest allocation of '" +
                                                 device.info().name + "' (" + std::to_string(device.max_allocation()) + ")");

  const std::string options =
      "-DAQV_IN_CHANNELS=" + std::to_string(plan_.in_channels) + " -DAQV_CHANNELS=" + std::to_string(C) +
      " -DAQV_SCALES=" + std::to_string(S) + " -DAQV_PASSES=" + std::to_string(P) + " -DAQV_VEC=" +
      std::to_string(tuning_.vec) + " -DAQV_UNROLL=" + std::to_string(tuning_.unroll) + " -DAQV_FUSED_TRANSPOSE=" + std::to_string(tuning_.fused_transpose ? 1 : 0) +
      " -DAQV_TILE=" + std::to_string(tuning_.tile) + " -DAQV_HIST_PARTS=" + std::to_string(tuning_.hist_parts) +
      " -DAQV_BOUNDS_WG=" + std::to_string(tuning_.bounds_wg) + " -DAQV_OUTPUT_MODE=" +
      std::to_string(balance_ ? AQV_MSRCR_OUTPUT_BALANCE : AQV_MSRCR_OUTPUT_GAIN_OFFSET);
  cl_program program = device.program("msrcr", options);
  k_load_ = device.create_kernel(program, "msrcr_load");
  k_box_ = device.create_kernel(program, "box_passes");
  k_transpose_ = device.create_kernel(program, "box_transpose");
  k_combine_ = device.create_kernel(program, "msrcr_combine");
  k_histogram_ = device.create_kernel(program, "msrcr_histogram");
  k_bounds_ = device.create_kernel(program, "msrcr_bounds");
  k_output_ = device.create_kernel(program, "msrcr_output");
  auto max_wg = [&](const KernelHandle& kernel) { return device.max_work_group(kernel.get()); };
  const std::size_t tile_items = std::size_t(tuning_.tile) * std::size_t(tuning_.tile);
  if ((!tuning_.fused_transpose && max_wg(k_transpose_) < tile_items) ||
      (balance_ && max_wg(k_bounds_) < std::size_t(tuning_.bounds_wg)))
    throw Error(ErrorKind::device, "OpenCL device '" + device.info().name +
                                       "' cannot run the MSRCR kernels' fixed work-groups (" + std::to_string(tile_items) +
                                       " and " + std::to_string(tuning_.bounds_wg) + " work-items)");
  // Fit the flexible work-groups under every kernel's own limit.
  fit_work_group(tuning_.pixel_local, std::min({max_wg(k_load_), max_wg(k_combine_), max_wg(k_histogram_), max_wg(k_output_)}));
  tuning_.box_local = std::min(tuning_.box_local, floor_pow2(max_wg(k_box_)));

  // Constants, uploaded once: the value tables and the per-(pass, scale) box constants.
  const auto& tab = plan_.tables;
  std::vector<float> tables;
  tables.insert(tables.end(), tab.ln_cell.begin(), tab.ln_cell.end());
  tables.insert(tables.end(), tab.inv_cell.begin(), tab.inv_cell.end());
  tables.insert(tables.end(), tab.ln_pixel.begin(), tab.ln_pixel.end());
  tables.insert(tables.end(), tab.ln_alpha_pixel.begin(), tab.ln_alpha_pixel.end());
  tables.insert(tables.end(), tab.ln_sum.begin(), tab.ln_sum.end());
  std::vector<cl_int> radii;
  std::vector<float> weights;
  for (int k = 0; k < P; ++k)
    for (int s = 0; s < S; ++s) {
      const auto& pass = plan_.passes[std::size_t(s)][std::size_t(k)];
      radii.push_back(pass.radius);
      weights.push_back(pass.end_weight);
      weights.push_back(pass.inv_weight);
    }
  const cl_mem_flags constant = CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR;
  tables_ = buffer(tables.size() * sizeof(float), constant, tables.data());
  radii_ = buffer(radii.size() * sizeof(cl_int), constant, radii.data());
  weights_ = buffer(weights.size() * sizeof(float), constant, weights.data());

  intensity_ = buffer(std::size_t(C) * plane_ * sizeof(float));
  if (P > 1) ping0_ = buffer(scratch_bytes);
  if (P > 2) ping1_ = buffer(scratch_bytes);
  half_ = buffer(scratch_bytes);
  blurred_ = buffer(scratch_bytes);
  retinex_ = buffer(std::size_t(C) * rplane_ * sizeof(float));
  histogram_ = buffer(balance_ ? hist_copies_ * std::size_t(C) * AQV_MSRCR_HIST_BINS * sizeof(cl_uint) : sizeof(cl_uint));
  bounds_ = buffer(std::size_t(2 * C) * sizeof(cl_uint));
  balance_div_ = buffer(std::size_t(2 * C) * sizeof(cl_uint));
}

MemHandle ClMsrcr::buffer(std::size_t bytes, cl_mem_flags flags, const void* data) {
  cl_int err = CL_SUCCESS;
  MemHandle mem(create_buffer(device_.context(), flags, bytes, const_cast<void*>(data), &err));
  AQV_CL_CHECK_CODE("clCreateBuffer", err);
  return mem;
}

void ClMsrcr::dispatch_pixels(ClStream& stream, cl_kernel kernel, const char* step) {
  const std::size_t groups = (std::size_t(plan_.width) + std::size_t(tuning_.vec) - 1) / std::size_t(tuning_.vec);
  const std::size_t global[2] = {round_up(groups, tuning_.pixel_local[0]),
                                 round_up(std::size_t(plan_.height), tuning_.pixel_local[1])};
  stream.dispatch(step, kernel, 2, global, tuning_.pixel_local);
}

void ClMsrcr::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem input = device_.image_of(src, "MSRCR input").mem();
  const cl_mem output = device_.image_of(dst, "MSRCR output").mem();
  const std::size_t w = std::size_t(plan_.width), h = std::size_t(plan_.height);
  const std::size_t planes = std::size_t(plan_.planes()), T = std::size_t(tuning_.tile), vec = std::size_t(tuning_.vec);
  const cl_int W = as_int(w), H = as_int(h), CP = as_int(cols_p_), RP = as_int(rows_p_), PL = as_int(plane_);
  const cl_int RPL = as_int(rplane_), S = plan_.scales(), NP = as_int(planes), one = 1;
  const cl_mem intensity = intensity_.get(), half = half_.get(), blurred = blurred_.get();
  const cl_mem ping0 = ping0_.get(), ping1 = ping1_.get(), radii = radii_.get(), weights = weights_.get();
  const bool fused = tuning_.fused_transpose;

  set_args(k_load_.get(), "msrcr_load", input, intensity, W, H, CP, PL);
  {
    const std::size_t groups = cols_p_ / vec;
    const std::size_t global[2] = {round_up(groups, tuning_.pixel_local[0]), round_up(h, tuning_.pixel_local[1])};
    s.dispatch("msrcr_load", k_load_.get(), 2, global, tuning_.pixel_local);
  }
  // Columns: intensity -> half (transposed when fused, else in place and transposed into blurred).
  // Rows: the transposed planes -> blurred (transposed back when fused, else via half).
  auto box = [&](const char* step, cl_mem from, cl_int src_div, cl_mem to, std::size_t cols, std::size_t rows,
                 std::size_t stride, std::size_t dst_stride) {
    const std::size_t unroll = std::size_t(tuning_.unroll);
    const std::size_t groups = (stride / vec + unroll - 1) / unroll;
    set_args(k_box_.get(), "box_passes", from, src_div, ping0, ping1, to, radii, weights, as_int(groups), as_int(cols),
             as_int(rows), as_int(stride), as_int(dst_stride), PL, NP);
    const std::size_t global[2] = {round_up(groups, tuning_.box_local), planes}, local[2] = {tuning_.box_local, 1};
    s.dispatch(step, k_box_.get(), 2, global, local);
  };
  auto transpose = [&](cl_mem from, cl_mem to, cl_int in_cols, cl_int in_rows, cl_int in_stride, cl_int out_stride) {
    set_args(k_transpose_.get(), "box_transpose", from, to, in_cols, in_rows, in_stride, out_stride, PL);
    const std::size_t global[3] = {round_up(std::size_t(out_stride), T), round_up(std::size_t(in_cols), T), planes};
    const std::size_t local[3] = {T, T, 1};
    s.dispatch("box_transpose", k_transpose_.get(), 3, global, local);
  };
  if (fused) {
    box("box_columns", intensity, S, half, w, h, cols_p_, rows_p_);
    box("box_rows", half, one, blurred, h, w, rows_p_, cols_p_);
  } else {
    box("box_columns", intensity, S, half, w, h, cols_p_, cols_p_);
    transpose(half, blurred, W, H, CP, RP);
    box("box_rows", blurred, one, half, h, w, rows_p_, rows_p_);
    transpose(half, blurred, H, W, RP, CP);
  }
  set_args(k_combine_.get(), "msrcr_combine", input, blurred, tables_.get(), retinex_.get(), W, H, CP, PL, RPL,
           plan_.inv_scales);
  dispatch_pixels(s, k_combine_.get(), "msrcr_combine");
  if (balance_) {
    const cl_uint zero = 0;
    cl_event event = nullptr;
    AQV_CL_CHECK(clEnqueueFillBuffer(s.queue(), histogram_.get(), &zero, sizeof zero, 0,
                                     hist_copies_ * std::size_t(plan_.out_channels) * AQV_MSRCR_HIST_BINS * sizeof(cl_uint),
                                     0, nullptr, &event));
    s.record("msrcr_histogram_clear", event);
    set_args(k_histogram_.get(), "msrcr_histogram", retinex_.get(), histogram_.get(), W, H, CP, RPL);
    if (tuning_.hist_parts > 0) {
      const std::size_t global[2] = {std::size_t(tuning_.hist_parts), std::size_t(plan_.out_channels)}, local[2] = {1, 1};
      s.dispatch("msrcr_histogram", k_histogram_.get(), 2, global, local);
    } else {
      dispatch_pixels(s, k_histogram_.get(), "msrcr_histogram");
    }
    const cl_uint rank_lo = plan_.rank_lo, rank_hi = plan_.rank_hi;
    set_args(k_bounds_.get(), "msrcr_bounds", histogram_.get(), bounds_.get(), balance_div_.get(), rank_lo, rank_hi);
    const std::size_t global = std::size_t(tuning_.bounds_wg) * std::size_t(plan_.out_channels);
    const std::size_t local = std::size_t(tuning_.bounds_wg);
    s.dispatch("msrcr_bounds", k_bounds_.get(), 1, &global, &local);
  }
  set_args(k_output_.get(), "msrcr_output", retinex_.get(), bounds_.get(), balance_div_.get(), output, W, H, CP, RPL,
           plan_.params.gain, plan_.params.offset);
  dispatch_pixels(s, k_output_.get(), "msrcr_output");
}

void ClMsrcr::enqueue_read_intermediates(Stream& stream, std::vector<float>& blurred, std::vector<float>& retinex,
                                         std::vector<std::uint32_t>& bounds) {
  ClStream& s = device_.stream_of(stream);
  const std::size_t w = std::size_t(plan_.width), h = std::size_t(plan_.height), n = w * h;
  const std::size_t planes = std::size_t(plan_.planes()), C = std::size_t(plan_.out_channels);
  blurred.resize(planes * n);
  retinex.resize(C * n);
  const std::size_t origin[3] = {0, 0, 0};
  cl_event event = nullptr;
  {
    const std::size_t region[3] = {w * sizeof(float), h, planes};
    AQV_CL_CHECK(clEnqueueReadBufferRect(s.queue(), blurred_.get(), CL_FALSE, origin, origin, region,
                                         cols_p_ * sizeof(float), plane_ * sizeof(float), w * sizeof(float),
                                         n * sizeof(float), blurred.data(), 0, nullptr, &event));
    s.record("read_blurred", event);
  }
  {
    const std::size_t region[3] = {w * sizeof(float), h, C};
    AQV_CL_CHECK(clEnqueueReadBufferRect(s.queue(), retinex_.get(), CL_FALSE, origin, origin, region,
                                         cols_p_ * sizeof(float), rplane_ * sizeof(float), w * sizeof(float),
                                         n * sizeof(float), retinex.data(), 0, nullptr, &event));
    s.record("read_retinex", event);
  }
  if (balance_) {
    bounds.resize(2 * C);
    AQV_CL_CHECK(clEnqueueReadBuffer(s.queue(), bounds_.get(), CL_FALSE, 0, 2 * C * sizeof(cl_uint), bounds.data(), 0,
                                     nullptr, &event));
    s.record("read_bounds", event);
  } else {
    bounds.clear();
  }
}

}  // namespace

std::unique_ptr<Msrcr> make(ClDevice& device, const Msrcr::Spec& spec) { return std::make_unique<ClMsrcr>(device, spec); }

}  // namespace aquavis::opencl
