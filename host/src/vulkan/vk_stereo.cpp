// Semi-global matching on the Vulkan backend (the stereo-matcher family), bit for bit
// reference::census_transform .. reference::select_disparities. One enqueue records, in the stream's
// command buffer (the stream puts a barrier before every command):
//  - stereo_census: both images' census words, one invocation per pixel;
//  - stereo_costs: the u8 cost volume, 4 costs per word, one invocation per pixel;
//  - stereo_paths once per path direction, one invocation per path line walking it with its path-cost
//    vector in private memory; the first writes the 16-bit sums, the others add to them;
//  - stereo_select: winner, uniqueness, left-right check and sub-pixel, one invocation per output word.
// Layouts and push constants: kernels/common/stereo_abi.h. The census, cost and sum buffers are the op's
// scratch; every word of them is written before it is read in each enqueue, so nothing is cleared.
#include <array>
#include <string>
#include <utility>

#include "aquavis/ops/stereo_matcher.hpp"
#include "stereo_abi.h"
#include "stereo_constants.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

AQV_VK_PUSH_STRUCT(StereoPush, AQV_STEREO_PUSH)
static_assert(storage_bindings({AQV_STEREO_BINDING_LEFT, AQV_STEREO_BINDING_RIGHT, AQV_STEREO_BINDING_CENSUS,
                                AQV_STEREO_BINDING_COSTS, AQV_STEREO_BINDING_SUMS, AQV_STEREO_BINDING_OUTPUT}));

// Path lines per workgroup: a frame has only a few hundred lines per direction, so small groups keep
// every core of a CPU-emulated device (lavapipe) busy.
constexpr std::uint32_t path_local = 8;

class VulkanStereoMatcher final : public StereoMatcher {
 public:
  VulkanStereoMatcher(VulkanDevice& device, const Spec& spec);
  ~VulkanStereoMatcher() override { device_.wait_idle(); }  // submitted work may still use the scratch buffers
  VulkanStereoMatcher(const VulkanStereoMatcher&) = delete;
  VulkanStereoMatcher& operator=(const VulkanStereoMatcher&) = delete;

 protected:
  void record(Stream& stream, const DeviceImage& left, const DeviceImage& right, DeviceImage& disparity) override;

 private:
  VulkanDevice& device_;
  StereoPush push_;
  std::uint64_t pixels_ = 0;
  Buffer census_, costs_, sums_;
  VkPipeline census_pipeline_ = VK_NULL_HANDLE, costs_pipeline_ = VK_NULL_HANDLE, paths_pipeline_ = VK_NULL_HANDLE,
             select_pipeline_ = VK_NULL_HANDLE;
  Grid census_grid_, pixel_grid_, select_grid_;
};

VulkanStereoMatcher::VulkanStereoMatcher(VulkanDevice& device, const Spec& spec) : StereoMatcher(spec), device_(device) {
  const reference::SgmParams& p = spec.params;
  const std::uint32_t nd = std::uint32_t(p.num_disparities);
  pixels_ = std::uint64_t(spec.width) * std::uint64_t(spec.height);
  const std::uint32_t cost_words = (nd + 3) / 4, sum_words = (nd + 1) / 2;
  // Descriptors cover whole buffers and the shaders index words with 32-bit uints: the sum volume, the
  // largest buffer, must fit maxStorageBufferRange.
  const std::uint64_t census_bytes = 4 * 4 * pixels_, costs_bytes = 4 * cost_words * pixels_, sums_bytes = 4 * sum_words * pixels_;
  const std::uint64_t limit = device.limits().maxStorageBufferRange;
  for (auto [bytes, what] : {std::pair{sums_bytes, "aggregated costs"}, {costs_bytes, "matching costs"}, {census_bytes, "census words"}})
    if (bytes > limit)
      throw Error(ErrorKind::invalid_argument, "stereo matching of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                                   " with " + std::to_string(nd) + " disparities needs " + std::to_string(bytes) +
                                                   " bytes of " + what + ", more than this device's maxStorageBufferRange (" +
                                                   std::to_string(limit) + "); use a smaller image or fewer disparities");
  push_.width = std::uint32_t(spec.width);
  push_.height = std::uint32_t(spec.height);
  push_.cost_words = cost_words;
  push_.sum_words = sum_words;
  push_.min_disparity = std::uint32_t(p.min_disparity);
  push_.p1 = std::uint32_t(p.p1);
  push_.p2 = std::uint32_t(p.p2);
  push_.p2_gradient = std::uint32_t(p.p2_gradient);
  push_.outside_cost = std::uint32_t(p.outside_cost);
  push_.uniqueness = std::uint32_t(p.uniqueness);
  push_.lr_max_diff = p.lr_max_diff;
  push_.subpixel = p.subpixel ? 1u : 0u;

  constexpr VkBufferUsageFlags usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  census_ = Buffer(device, census_bytes, usage, MemoryUse::device);
  costs_ = Buffer(device, costs_bytes, usage, MemoryUse::device);
  sums_ = Buffer(device, sums_bytes, usage, MemoryUse::device);

  const std::uint32_t local = device.local_size();
  std::array<std::uint32_t, AQV_STEREO_SPEC_COUNT> k{};
  k[AQV_STEREO_SPEC_LOCAL_SIZE] = local;
  k[AQV_STEREO_SPEC_DISPARITIES] = nd;
  census_pipeline_ = device.pipeline("stereo_census", k);
  costs_pipeline_ = device.pipeline("stereo_costs", k);
  select_pipeline_ = device.pipeline("stereo_select", k);
  k[AQV_STEREO_SPEC_LOCAL_SIZE] = std::min(path_local, local);
  paths_pipeline_ = device.pipeline("stereo_paths", k);
  census_grid_ = device.grid(2 * pixels_, local);
  pixel_grid_ = device.grid(pixels_, local);
  select_grid_ = device.grid((pixels_ + 1) / 2, local);
}

void VulkanStereoMatcher::record(Stream& stream, const DeviceImage& left, const DeviceImage& right, DeviceImage& disparity) {
  VulkanStream& s = device_.stream_of(stream);
  const VkBuffer l = device_.image_of(left, "stereo left image").buffer.handle();
  const VkBuffer r = device_.image_of(right, "stereo right image").buffer.handle();
  const VkBuffer out = device_.image_of(disparity, "stereo disparity").buffer.handle();
  const VkDescriptorSet set = s.descriptor_set();
  const std::array<BufferBinding, 6> buffers{{{AQV_STEREO_BINDING_LEFT, l},
                                              {AQV_STEREO_BINDING_RIGHT, r},
                                              {AQV_STEREO_BINDING_CENSUS, census_.handle()},
                                              {AQV_STEREO_BINDING_COSTS, costs_.handle()},
                                              {AQV_STEREO_BINDING_SUMS, sums_.handle()},
                                              {AQV_STEREO_BINDING_OUTPUT, out}}};
  bind_whole_buffers(device_.handle(), set, buffers);

  StereoPush push = push_;
  push.items = std::uint32_t(2 * pixels_);
  s.dispatch("stereo_census", census_pipeline_, set, push, census_grid_);
  push.items = std::uint32_t(pixels_);
  s.dispatch("stereo_costs", costs_pipeline_, set, push, pixel_grid_);
  const std::uint32_t local = std::min(path_local, device_.local_size());
  for (int i = 0; i < params().paths; ++i) {
    const reference::PathDirection dir = reference::path_direction(i);
    push.dx = dir.dx;
    push.dy = dir.dy;
    push.accumulate = i == 0 ? 0u : 1u;
    push.items = dir.dy == 0 ? push.height : dir.dx == 0 ? push.width : push.width + push.height - 1;
    s.dispatch("stereo_paths", paths_pipeline_, set, push, device_.grid(push.items, local));
  }
  push.items = std::uint32_t((pixels_ + 1) / 2);
  s.dispatch("stereo_select", select_pipeline_, set, push, select_grid_);
}

}  // namespace

std::unique_ptr<StereoMatcher> make(VulkanDevice& device, const StereoMatcher::Spec& spec) {
  return std::make_unique<VulkanStereoMatcher>(device, spec);
}

}  // namespace aquavis::vk
