// Mask post-processing on OpenCL: kernels/opencl/regions.cl. Each enqueue records, in order:
//   regions_roi / regions_erode[_roi] / regions_dilate[_roi]  mask &= roi, then the morphology passes,
//                  ping-ponging between the mask and a scratch buffer (the roi fused into the first pass;
//                  regions_copy brings an odd pass count's result back into the mask)
//   regions_clear  the two counters (clEnqueueFillBuffer): the only per-frame fill, since the labels and
//                  statistics of a pixel are written before they are read
//   regions_init, regions_merge, regions_stats, regions_compact  union-find labelling with atomic_min,
//                  per-root statistics, one record per region with area >= min_area
//   regions_filter (RegionParams::mask_min_area only) the 255 pixels of the regions below min_area set to 0
//                  in the mask, by the areas in the statistics; without it neither enqueued nor created
//   regions_read   the counters and the records, into host memory of this object (non-blocking)
// The roots are the regions' first pixels in raster order, so the result does not depend on the order
// the atomics ran in. A work-item owns a row segment of AQV_SEG pixels: one on GPUs, vec x unroll of the
// tuning on CPU devices such as PoCL (which run a work-group as a loop on one core). Runs of pixels in a
// row, cut into pieces of at most AQV_RUN, cost one union and one set of statistics atomics per piece
// instead of per pixel, which keeps a nearly full mask from serialising on one root. When a frame has more
// regions than the download held, collect() grows the record buffer and runs regions_compact again: it
// reads only the labels and statistics, which stay until the next enqueue.
#include <algorithm>
#include <climits>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "aquavis/ops/mask_regions.hpp"  // before region_records.hpp, which uses RegionList without it
#include "../core/region_records.hpp"
#include "cl_device.hpp"
#include "region_constants.h"

namespace aquavis::opencl {
namespace {

class ClMaskRegions final : public MaskRegions {
 public:
  ClMaskRegions(ClDevice& device, const Spec& spec);
  RegionList collect(Stream& stream) override;

 protected:
  void record(Stream& stream, DeviceImage& mask, const DeviceImage* roi) override;

 private:
  MemHandle buffer(std::size_t bytes) const;
  void allocate_results(std::size_t capacity);
  void dispatch_segments(ClStream& stream, cl_kernel kernel, const char* step);  // one work-item per row segment
  void enqueue_clear(ClStream& stream);
  void enqueue_compact_and_read(ClStream& stream);
  // Areas are below 2^32 - 1, so a larger min_area keeps nothing, as UINT_MAX does.
  cl_uint min_area() const { return static_cast<cl_uint>(std::min<std::int64_t>(params().min_area, UINT_MAX)); }

  ClDevice& device_;
  std::size_t pixels_ = 0;
  std::size_t segment_ = 1;  // AQV_SEG
  std::size_t local_[2] = {1, 1};
  KernelHandle k_roi_, k_erode_, k_dilate_, k_erode_roi_, k_dilate_roi_, k_init_, k_merge_, k_stats_, k_compact_;
  KernelHandle k_filter_;  // mask_min_area only
  MemHandle scratch_, labels_, stats_;
  // Counters (AQV_REGION_COUNTER_WORDS) then `capacity_` records: one buffer, one download per frame.
  MemHandle results_;
  std::size_t capacity_ = 0;
  std::shared_ptr<std::vector<cl_uint>> host_results_;  // kept alive by the stream while the read runs
  bool enqueued_ = false;
};

ClMaskRegions::ClMaskRegions(ClDevice& device, const Spec& spec) : MaskRegions(spec), device_(device) {
  const ImageDesc& mask = mask_desc();
  pixels_ = mask.pixels();
  // Labels are 32-bit pixel indices with UINT_MAX for the background; statistics are one record per pixel.
  if (pixels_ >= std::size_t(UINT_MAX))
    throw Error(ErrorKind::invalid_argument, "mask regions on OpenCL take masks of less than 2^32 - 1 pixels, got " +
                                                 to_string(mask));
  const std::size_t stats_bytes = pixels_ * AQV_REGION_RECORD_WORDS * sizeof(cl_uint);
  if (stats_bytes > device.max_allocation())
    throw Error(ErrorKind::invalid_argument, "mask regions on " + to_string(mask) + " need " + std::to_string(stats_bytes) +
                                                 " bytes of region statistics, more than the largest allocation of '" +
                                                 device.info().name + "' (" + std::to_string(device.max_allocation()) + ")");

  const Tuning& t = device.tuning();
  segment_ = std::size_t(t.vec) * std::size_t(t.unroll);
  // Pieces of at least 32 pixels: a region filling whole rows costs a few unions and atomics per row.
  const std::size_t run = round_up(32, segment_);
  const std::string options = "-DAQV_VEC=" + std::to_string(t.vec) + " -DAQV_SEG=" + std::to_string(segment_) +
                              " -DAQV_RUN=" + std::to_string(run);
  cl_program program = device.program("regions", options);
  std::size_t limit = SIZE_MAX;
  for (auto [kernel, name] : {std::pair{&k_roi_, "regions_roi"}, {&k_erode_, "regions_erode"}, {&k_dilate_, "regions_dilate"},
                              {&k_erode_roi_, "regions_erode_roi"}, {&k_dilate_roi_, "regions_dilate_roi"},
                              {&k_init_, "regions_init"}, {&k_merge_, "regions_merge"}, {&k_stats_, "regions_stats"},
                              {&k_compact_, "regions_compact"}}) {
    *kernel = device.create_kernel(program, name);
    limit = std::min(limit, device.max_work_group(kernel->get()));
  }
  if (params().mask_min_area) {
    k_filter_ = device.create_kernel(program, "regions_filter");
    limit = std::min(limit, device.max_work_group(k_filter_.get()));
  }
  // One work-group shape for every kernel, under each kernel's own limit.
  local_[0] = t.pixel_local[0];
  local_[1] = t.pixel_local[1];
  fit_work_group(local_, limit);

  if (!params().morphology.empty()) scratch_ = buffer(round_up(pixels_, 4));
  labels_ = buffer(pixels_ * sizeof(cl_uint));
  stats_ = buffer(stats_bytes);
  allocate_results(AQV_REGION_INITIAL_CAPACITY);
  // Touched once now, on a queue of its own, so that the first frame does not pay for the first writes to
  // the pages of the statistics (measured: 0.25 s at 1920x1080 on PoCL). The contents do not matter.
  cl_int err = CL_SUCCESS;
  QueueHandle queue(clCreateCommandQueue(device.context(), device.device_id(), 0, &err));
  AQV_CL_CHECK_CODE("clCreateCommandQueue", err);
  const cl_uint zero = 0;
  AQV_CL_CHECK(clEnqueueFillBuffer(queue.get(), labels_.get(), &zero, sizeof zero, 0, pixels_ * sizeof(cl_uint), 0, nullptr,
                                   nullptr));
  AQV_CL_CHECK(clEnqueueFillBuffer(queue.get(), stats_.get(), &zero, sizeof zero, 0, stats_bytes, 0, nullptr, nullptr));
  AQV_CL_CHECK(clFinish(queue.get()));
}

MemHandle ClMaskRegions::buffer(std::size_t bytes) const {
  cl_int err = CL_SUCCESS;
  MemHandle mem(create_buffer(device_.context(), CL_MEM_READ_WRITE, bytes, nullptr, &err));
  AQV_CL_CHECK_CODE("clCreateBuffer", err);
  return mem;
}

void ClMaskRegions::allocate_results(std::size_t capacity) {
  const std::size_t words = AQV_REGION_COUNTER_WORDS + capacity * AQV_REGION_RECORD_WORDS;
  results_ = buffer(words * sizeof(cl_uint));
  host_results_ = std::make_shared<std::vector<cl_uint>>(words, 0u);
  capacity_ = capacity;
}

void ClMaskRegions::dispatch_segments(ClStream& stream, cl_kernel kernel, const char* step) {
  const std::size_t segments = (std::size_t(mask_desc().width) + segment_ - 1) / segment_;
  const std::size_t global[2] = {round_up(segments, local_[0]), round_up(std::size_t(mask_desc().height), local_[1])};
  stream.dispatch(step, kernel, 2, global, local_);
}

void ClMaskRegions::enqueue_clear(ClStream& stream) {
  const cl_uint zero = 0;
  cl_event event = nullptr;
  AQV_CL_CHECK(clEnqueueFillBuffer(stream.queue(), results_.get(), &zero, sizeof zero, 0,
                                   AQV_REGION_COUNTER_WORDS * sizeof(cl_uint), 0, nullptr, &event));
  stream.record("regions_clear", event);
}

void ClMaskRegions::enqueue_compact_and_read(ClStream& stream) {
  const cl_uint w = static_cast<cl_uint>(mask_desc().width), h = static_cast<cl_uint>(mask_desc().height);
  const cl_uint capacity = static_cast<cl_uint>(capacity_);
  const cl_mem labels = labels_.get(), stats = stats_.get(), results = results_.get();
  set_args(k_compact_.get(), "regions_compact", labels, stats, results, capacity, min_area(), w, h);
  dispatch_segments(stream, k_compact_.get(), "regions_compact");
  cl_event event = nullptr;
  AQV_CL_CHECK(clEnqueueReadBuffer(stream.queue(), results, CL_FALSE, 0, host_results_->size() * sizeof(cl_uint),
                                   host_results_->data(), 0, nullptr, &event));
  stream.record("regions_read", event);
  stream.keep_alive(host_results_);
}

void ClMaskRegions::record(Stream& stream, DeviceImage& mask, const DeviceImage* roi) {
  ClStream& s = device_.stream_of(stream);
  const cl_mem mask_mem = device_.image_of(mask, "region mask").mem();
  const cl_mem roi_mem = roi ? device_.image_of(*roi, "region of interest").mem() : nullptr;
  const cl_uint w = static_cast<cl_uint>(mask_desc().width), h = static_cast<cl_uint>(mask_desc().height);

  // Region of interest and morphology: pass k reads the mask when k is even, the scratch buffer when odd.
  const std::string& passes = params().morphology;
  if (passes.empty() && roi) {
    set_args(k_roi_.get(), "regions_roi", mask_mem, roi_mem, w, h);
    dispatch_segments(s, k_roi_.get(), "regions_roi");
  }
  for (std::size_t k = 0; k < passes.size(); ++k) {
    const bool erode = passes[k] == 'e';
    const cl_mem src = k % 2 == 0 ? mask_mem : scratch_.get();
    const cl_mem dst = k % 2 == 0 ? scratch_.get() : mask_mem;
    const char* step = erode ? "regions_erode" : "regions_dilate";
    if (k == 0 && roi) {
      cl_kernel kernel = (erode ? k_erode_roi_ : k_dilate_roi_).get();
      set_args(kernel, erode ? "regions_erode_roi" : "regions_dilate_roi", src, roi_mem, dst, w, h);
      dispatch_segments(s, kernel, step);
    } else {
      cl_kernel kernel = (erode ? k_erode_ : k_dilate_).get();
      set_args(kernel, step, src, dst, w, h);
      dispatch_segments(s, kernel, step);
    }
  }
  if (passes.size() % 2 == 1) {
    cl_event event = nullptr;
    AQV_CL_CHECK(clEnqueueCopyBuffer(s.queue(), scratch_.get(), mask_mem, 0, 0, pixels_, 0, nullptr, &event));
    s.record("regions_copy", event);
  }

  const cl_mem labels = labels_.get(), stats = stats_.get(), results = results_.get();
  enqueue_clear(s);
  set_args(k_init_.get(), "regions_init", mask_mem, labels, stats, results, w, h);
  dispatch_segments(s, k_init_.get(), "regions_init");
  set_args(k_merge_.get(), "regions_merge", mask_mem, labels, w, h);
  dispatch_segments(s, k_merge_.get(), "regions_merge");
  set_args(k_stats_.get(), "regions_stats", mask_mem, labels, stats, w, h);
  dispatch_segments(s, k_stats_.get(), "regions_stats");
  if (k_filter_) {
    set_args(k_filter_.get(), "regions_filter", mask_mem, labels, stats, min_area(), w, h);
    dispatch_segments(s, k_filter_.get(), "regions_filter");
  }
  enqueue_compact_and_read(s);
  enqueued_ = true;
}

RegionList ClMaskRegions::collect(Stream& stream) {
  if (!enqueued_) return {};
  const std::size_t count = (*host_results_)[AQV_REGION_COUNTER_REGIONS];
  const std::int64_t foreground = (*host_results_)[AQV_REGION_COUNTER_FOREGROUND];
  if (count > capacity_) {
    // The next power of two (at most one record per pixel), kept for the frames that follow.
    std::size_t capacity = capacity_;
    while (capacity < count) capacity *= 2;
    allocate_results(std::max(count, std::min(capacity, pixels_)));
    ClStream& s = device_.stream_of(stream);
    enqueue_clear(s);
    enqueue_compact_and_read(s);
    s.finish();
    const std::size_t recount = (*host_results_)[AQV_REGION_COUNTER_REGIONS];
    if (recount != count)
      throw Error(ErrorKind::device, "OpenCL mask regions on '" + device_.info().name + "' counted " + std::to_string(count) +
                                         " regions, then " + std::to_string(recount) + " when collecting them again");
  }
  return regions_from_records(host_results_->data() + AQV_REGION_COUNTER_WORDS, count, foreground);
}

}  // namespace

std::unique_ptr<MaskRegions> make(ClDevice& device, const MaskRegions::Spec& spec) {
  return std::make_unique<ClMaskRegions>(device, spec);
}

}  // namespace aquavis::opencl
