// Mask post-processing on the Vulkan backend (MaskRegions), equal to the CPU backend: mask &= roi, the
// 3x3 morphology passes, then the 8-connected regions of reference::connected_regions. One enqueue
// records, in the stream's command buffer:
//  - one dispatch of kernels/vulkan/regions_morphology.comp per pass, ping-ponging between the mask
//    image and a scratch buffer (the roi AND fused into the first pass, or a pass of its own when there
//    is no morphology); after an odd number of passes a copy brings the result back into the mask;
//  - the union-find labelling of kernels/vulkan/regions_label.comp (init, merge, stats, compact; see
//    that file) over a label plane and a per-root statistics plane that stay on the device;
//  - with RegionParams::mask_min_area, its filter step: one dispatch, one invocation per mask word, that
//    clears the 255 pixels of the regions below min_area from the mask (bound as the target) by the
//    areas the statistics plane already holds; without the option nothing of it is recorded;
//  - the download of the two counters and of the first `capacity` region records into the staging
//    arena, copied to host memory when the submission completes.
// The labels and statistics of a pixel are written by init before anything reads them, so no plane is
// cleared per frame; only the counters are. collect() turns the records into the RegionList with
// regions_from_records (shared with the OpenCL backend). When a frame has more regions than records
// were downloaded, collect() grows the record buffer, records the compaction and download again (the
// planes still hold the frame's labels) and waits for them.
#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <string>
#include <utility>

#include "aquavis/ops/mask_regions.hpp"  // before region_records.hpp, which needs RegionList
#include "../core/region_records.hpp"
#include "region_constants.h"
#include "regions_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

// The kernels' bindings, constants and push block: kernels/common/regions_abi.h.
AQV_VK_PUSH_STRUCT(RegionsPush, AQV_REGIONS_PUSH)
static_assert(storage_bindings({AQV_REGIONS_BINDING_SOURCE, AQV_REGIONS_BINDING_TARGET, AQV_REGIONS_BINDING_ROI,
                                AQV_REGIONS_BINDING_LABELS, AQV_REGIONS_BINDING_STATS, AQV_REGIONS_BINDING_RESULTS}));

// The PASS constant of regions_morphology.comp.
enum class MorphologyPass : std::uint32_t {
  roi_only = AQV_REGIONS_PASS_ROI_ONLY,
  erode = AQV_REGIONS_PASS_ERODE,
  dilate = AQV_REGIONS_PASS_DILATE
};
// The STEP constant of regions_label.comp.
enum class LabelStep : std::uint32_t {
  init = AQV_REGIONS_STEP_INIT,
  merge = AQV_REGIONS_STEP_MERGE,
  stats = AQV_REGIONS_STEP_STATS,
  compact = AQV_REGIONS_STEP_COMPACT,
  filter = AQV_REGIONS_STEP_FILTER
};

// Row segment of one labelling invocation: long enough that most runs fit in one, short enough that a
// frame still has many thousand invocations.
constexpr std::uint32_t segment_pixels = 32;
// Words of a root's statistics: its record without the root.
constexpr std::uint64_t stat_words = AQV_REGION_RECORD_WORDS - 1;

constexpr VkBufferUsageFlags plane_usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkBufferUsageFlags scratch_usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;
constexpr VkBufferUsageFlags results_usage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

constexpr std::uint64_t results_bytes(std::uint64_t capacity) {
  return 4 * (AQV_REGION_COUNTER_WORDS + capacity * AQV_REGION_RECORD_WORDS);
}

class VulkanMaskRegions final : public MaskRegions {
 public:
  VulkanMaskRegions(VulkanDevice& device, const Spec& spec);
  ~VulkanMaskRegions() override { device_.wait_idle(); }  // submitted work may still use the planes
  VulkanMaskRegions(const VulkanMaskRegions&) = delete;
  VulkanMaskRegions& operator=(const VulkanMaskRegions&) = delete;

  RegionList collect(Stream& stream) override;

 protected:
  void record(Stream& stream, DeviceImage& mask, const DeviceImage* roi) override;

 private:
  // The counters and records of one enqueue, written by the completion of its submission; shared with
  // that completion, which may run after this op is gone.
  struct Download {
    std::vector<std::uint32_t> words;  // AQV_REGION_COUNTER_WORDS counters, then the records
    std::uint64_t enqueue = 0;         // which enqueue (1, 2, ...) they belong to; 0: none yet
  };
  struct Pass {
    VkPipeline pipeline = VK_NULL_HANDLE;
    const char* name = nullptr;
  };

  // A descriptor set of the stream's recording: the pass bindings as given, the planes and results.
  VkDescriptorSet bind(VulkanStream& s, VkBuffer source, VkBuffer target, VkBuffer roi) const;
  void record_compact_and_download(VulkanStream& s, VkDescriptorSet set);

  VulkanDevice& device_;
  std::uint32_t words_ = 0;  // uint words of a mask
  RegionsPush push_;
  Buffer scratch_, labels_, stats_, results_;
  std::uint32_t capacity_ = AQV_REGION_INITIAL_CAPACITY;  // records results_ holds
  std::vector<Pass> passes_;
  VkPipeline first_pass_with_roi_ = VK_NULL_HANDLE, roi_only_ = VK_NULL_HANDLE;
  VkPipeline init_ = VK_NULL_HANDLE, merge_ = VK_NULL_HANDLE, stats_pipeline_ = VK_NULL_HANDLE, compact_ = VK_NULL_HANDLE;
  VkPipeline filter_ = VK_NULL_HANDLE;  // mask_min_area only
  Grid word_grid_, segment_grid_, pixel_grid_;
  std::shared_ptr<Download> download_ = std::make_shared<Download>();
  std::uint64_t enqueues_ = 0;
  std::uint64_t collected_enqueue_ = 0;  // the enqueue `collected_` belongs to
  RegionList collected_;
};

VulkanMaskRegions::VulkanMaskRegions(VulkanDevice& device, const Spec& spec) : MaskRegions(spec), device_(device) {
  const RegionParams& params = spec.params;
  const ImageDesc& mask = spec.mask;
  // Descriptors cover whole buffers, and the statistics plane is the largest. Its limit, a uint32, also
  // keeps the shaders' 32-bit indices in range and every pixel index below NO_LABEL (2^32 - 1).
  const std::uint64_t pixels = std::uint64_t(mask.width) * std::uint64_t(mask.height);
  const std::uint64_t stats_bytes = 4 * stat_words * pixels;
  const std::uint64_t limit = device.limits().maxStorageBufferRange;
  if (stats_bytes > limit)
    throw Error(ErrorKind::invalid_argument, "mask regions of a " + to_string(mask) + " mask need region statistics of " +
                                                 std::to_string(stats_bytes) + " bytes, more than this device's maxStorageBufferRange (" +
                                                 std::to_string(limit) + "); use a smaller mask");

  words_ = std::uint32_t((pixels + 3) / 4);
  push_.width = std::uint32_t(mask.width);
  push_.height = std::uint32_t(mask.height);
  push_.pixels = std::uint32_t(pixels);
  push_.segments_per_row = (push_.width + segment_pixels - 1) / segment_pixels;
  // Areas never reach 2^32 - 1 pixels, so a larger min_area keeps no region either way.
  push_.min_area = std::uint32_t(std::min<std::int64_t>(params.min_area, 0xffffffff));

  if (!params.morphology.empty()) scratch_ = Buffer(device, mask.bytes(), scratch_usage, MemoryUse::device);
  labels_ = Buffer(device, 4 * pixels, plane_usage, MemoryUse::device);
  stats_ = Buffer(device, stats_bytes, plane_usage, MemoryUse::device);
  results_ = Buffer(device, results_bytes(capacity_), results_usage, MemoryUse::device);

  const std::uint32_t local = device.local_size();
  using Constants = std::array<std::uint32_t, AQV_REGIONS_SPEC_COUNT>;
  Constants k{};
  k[AQV_REGIONS_SPEC_LOCAL_SIZE] = local;
  auto morphology = [&](MorphologyPass pass, bool roi) {
    Constants m = k;
    m[AQV_REGIONS_SPEC_PASS] = std::uint32_t(pass);
    m[AQV_REGIONS_SPEC_ROI] = roi ? 1u : 0u;
    return device.pipeline("regions_morphology", m);
  };
  for (char pass : params.morphology) {
    const bool erode = pass == 'e';
    passes_.push_back({morphology(erode ? MorphologyPass::erode : MorphologyPass::dilate, false),
                       erode ? "regions_erode" : "regions_dilate"});
  }
  if (passes_.empty()) roi_only_ = morphology(MorphologyPass::roi_only, false);
  else first_pass_with_roi_ = morphology(params.morphology[0] == 'e' ? MorphologyPass::erode : MorphologyPass::dilate, true);
  auto label = [&](LabelStep step) {
    Constants l = k;
    l[AQV_REGIONS_SPEC_SEGMENT] = segment_pixels;
    l[AQV_REGIONS_SPEC_STEP] = std::uint32_t(step);
    return device.pipeline("regions_label", l);
  };
  init_ = label(LabelStep::init);
  merge_ = label(LabelStep::merge);
  stats_pipeline_ = label(LabelStep::stats);
  compact_ = label(LabelStep::compact);
  if (params.mask_min_area) filter_ = label(LabelStep::filter);
  word_grid_ = device.grid(words_, local);
  segment_grid_ = device.grid(std::uint64_t(push_.segments_per_row) * push_.height, local);
  pixel_grid_ = device.grid(pixels, local);
}

VkDescriptorSet VulkanMaskRegions::bind(VulkanStream& s, VkBuffer source, VkBuffer target, VkBuffer roi) const {
  const VkDescriptorSet set = s.descriptor_set();
  const std::array<std::pair<std::uint32_t, VkBuffer>, 6> buffers{{{AQV_REGIONS_BINDING_SOURCE, source},
                                                                   {AQV_REGIONS_BINDING_TARGET, target},
                                                                   {AQV_REGIONS_BINDING_ROI, roi},
                                                                   {AQV_REGIONS_BINDING_LABELS, labels_.handle()},
                                                                   {AQV_REGIONS_BINDING_STATS, stats_.handle()},
                                                                   {AQV_REGIONS_BINDING_RESULTS, results_.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  return set;
}

void VulkanMaskRegions::record(Stream& stream, DeviceImage& mask, const DeviceImage* roi) {
  VulkanStream& s = device_.stream_of(stream);
  const VkBuffer mask_buffer = device_.image_of(mask, "region mask").buffer.handle();
  // Without a roi the roi binding holds the mask: every binding a kernel declares must be valid.
  const VkBuffer roi_buffer = roi ? device_.image_of(*roi, "region of interest").buffer.handle() : mask_buffer;
  const VkBuffer scratch = scratch_ ? scratch_.handle() : mask_buffer;
  // Even passes read the mask and write the scratch buffer, odd ones the reverse; the labelling reads
  // the mask. The roi-only pass ANDs in place into the target binding: the mask.
  const VkDescriptorSet from_mask = bind(s, mask_buffer, scratch, roi_buffer);
  const VkDescriptorSet into_mask = bind(s, scratch, mask_buffer, roi_buffer);

  RegionsPush push = push_;
  push.items = words_;
  if (passes_.empty() && roi) s.dispatch("regions_roi", roi_only_, into_mask, push, word_grid_);
  for (std::size_t k = 0; k < passes_.size(); ++k) {
    const VkPipeline pipeline = k == 0 && roi ? first_pass_with_roi_ : passes_[k].pipeline;
    s.dispatch(passes_[k].name, pipeline, k % 2 == 0 ? from_mask : into_mask, push, word_grid_);
  }
  if (passes_.size() % 2 == 1) s.copy("regions_mask_copy", scratch_.handle(), 0, mask_buffer, 0, scratch_.size());

  s.fill(results_.handle(), 4 * AQV_REGION_COUNTER_WORDS, 0u);
  push.items = push_.segments_per_row * push_.height;
  s.dispatch("regions_init", init_, from_mask, push, segment_grid_);
  s.dispatch("regions_merge", merge_, from_mask, push, segment_grid_);
  s.dispatch("regions_stats", stats_pipeline_, from_mask, push, segment_grid_);
  if (filter_) {
    // The mask is the target binding of into_mask (the source there is the scratch buffer, or the mask).
    push.items = words_;
    s.dispatch("regions_filter", filter_, into_mask, push, word_grid_);
  }
  ++enqueues_;
  record_compact_and_download(s, from_mask);
}

void VulkanMaskRegions::record_compact_and_download(VulkanStream& s, VkDescriptorSet set) {
  RegionsPush push = push_;
  push.items = push_.pixels;
  push.capacity = capacity_;
  s.dispatch("regions_compact", compact_, set, push, pixel_grid_);
  const VkDeviceSize bytes = results_bytes(capacity_);
  const VulkanStream::StagingSlice slice = s.stage(bytes);
  s.copy("download", results_.handle(), 0, slice.buffer, slice.offset, bytes);
  s.on_complete(
      [download = download_, data = slice.data, bytes, enqueue = enqueues_] {
        download->words.resize(std::size_t(bytes / 4));
        std::memcpy(download->words.data(), data, std::size_t(bytes));
        download->enqueue = enqueue;
      },
      true);
}

RegionList VulkanMaskRegions::collect(Stream& stream) {
  if (enqueues_ == 0) throw Error(ErrorKind::invalid_argument, "mask regions: collect() before any enqueue()");
  if (download_->enqueue != enqueues_)
    throw Error(ErrorKind::invalid_argument, "mask regions: collect() before the stream of the last enqueue() was waited for");
  if (collected_enqueue_ == enqueues_) return collected_;
  std::uint32_t count = download_->words[AQV_REGION_COUNTER_REGIONS];
  const std::int64_t foreground = download_->words[AQV_REGION_COUNTER_FOREGROUND];
  if (count > capacity_) {
    // Room for all of them (a power of two, so that growing stays rare) and the compaction again: the
    // label and statistics planes still hold this frame.
    const std::uint64_t limit = device_.limits().maxStorageBufferRange;
    std::uint32_t capacity = std::bit_ceil(count);
    if (results_bytes(capacity) > limit) capacity = count;
    if (results_bytes(capacity) > limit)
      throw Error(ErrorKind::invalid_argument, "mask regions: " + std::to_string(count) + " regions need records of " +
                                                   std::to_string(results_bytes(capacity)) +
                                                   " bytes, more than this device's maxStorageBufferRange (" + std::to_string(limit) + ")");
    device_.wait_idle();  // the old record buffer may still be in use by another stream's work
    results_ = Buffer(device_, results_bytes(capacity), results_usage, MemoryUse::device);
    capacity_ = capacity;
    VulkanStream& s = device_.stream_of(stream);
    s.fill(results_.handle(), 4 * AQV_REGION_COUNTER_WORDS, 0u);
    // The compaction reads no mask: the label plane stands in for it in the mask binding.
    record_compact_and_download(s, bind(s, labels_.handle(), labels_.handle(), labels_.handle()));
    s.finish(std::chrono::seconds(30));
    count = download_->words[AQV_REGION_COUNTER_REGIONS];
  }
  collected_ = regions_from_records(download_->words.data() + AQV_REGION_COUNTER_WORDS, count, foreground);
  collected_enqueue_ = enqueues_;
  return collected_;
}

}  // namespace

std::unique_ptr<MaskRegions> make(VulkanDevice& device, const MaskRegions::Spec& spec) {
  return std::make_unique<VulkanMaskRegions>(device, spec);
}

}  // namespace aquavis::vk
