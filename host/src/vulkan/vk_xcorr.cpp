// Batched cross-correlation on the Vulkan backend (CrossCorrelation; reference::cross_correlate). One
// enqueue records one dispatch of kernels/vulkan/xcorr.comp reading the template and search tensors and
// writing the output tensor. The tiling is chosen here, once per plan, and baked into the pipeline as
// specialisation constants with the template size (so the shader's loops have fixed bounds); the map
// sizes travel as push constants.
#include <algorithm>
#include <array>
#include <bit>
#include <string>
#include <utility>

#include "aquavis/ops/cross_correlation.hpp"
#include "xcorr_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

// The kernel's bindings, constants and push block: kernels/common/xcorr_abi.h.
AQV_VK_PUSH_STRUCT(XCorrPush, AQV_XCORR_PUSH)
static_assert(storage_bindings({AQV_XCORR_BINDING_TEMPLATE, AQV_XCORR_BINDING_SEARCH, AQV_XCORR_BINDING_OUTPUT}));

// Outputs per invocation down a column (the shader's vec4 window).
constexpr std::uint32_t rows_per_thread = 4;
// Output columns per tile.
constexpr std::uint32_t max_tile_w = 32;
constexpr std::uint32_t max_invocations = 256;

// Up-channel workgroups may take several output planes: each search read then feeds more multiply-adds.
// On lavapipe (2 threads) 4 planes per workgroup ran the up-channel bench shapes 1.3-1.6x faster than 1;
// a GPU needs many workgroups rather than fewer reads, so planes are only grouped while enough remain.
constexpr std::uint64_t min_groups_software = 2;
constexpr std::uint64_t min_groups_gpu = 256;

std::uint32_t div_up(std::uint32_t a, std::uint32_t b) { return (a + b - 1) / b; }

struct Tiling {
  std::uint32_t tile_w = 1, tile_rows = 1, planes_per_group = 1, split = 1;
  std::uint32_t tiles_x = 1, tiles_y = 1, shared_floats = 1;
  std::uint32_t invocations() const { return tile_w * tile_rows * split; }
};

Tiling choose_tiling(const reference::XCorrPlan& p, const VkPhysicalDeviceLimits& limits, std::uint64_t min_groups) {
  const std::uint32_t oh = std::uint32_t(p.search_height - p.template_height + 1);
  const std::uint32_t ow = std::uint32_t(p.search_width - p.template_width + 1);
  const bool up = p.mode == reference::XCorrMode::up_channel;
  const std::uint32_t invocations = std::min({max_invocations, limits.maxComputeWorkGroupInvocations, limits.maxComputeWorkGroupSize[0]});
  Tiling t;
  t.tiles_x = div_up(ow, std::min({max_tile_w, invocations, ow}));
  t.tile_w = div_up(ow, t.tiles_x);
  const std::uint32_t thread_rows = div_up(oh, rows_per_thread);
  t.tiles_y = div_up(thread_rows, std::max(1u, invocations / t.tile_w));
  t.tile_rows = div_up(thread_rows, t.tiles_y);
  const std::uint32_t out_threads = t.tile_w * t.tile_rows;
  if (up) {
    // The most planes per workgroup (4, 2, 1) that still leaves the device enough workgroups.
    const std::uint64_t tiles = std::uint64_t(t.tiles_x) * t.tiles_y * std::uint64_t(p.count);
    for (t.planes_per_group = std::min(4u, std::uint32_t(p.out_channels)); t.planes_per_group > 1; t.planes_per_group /= 2)
      if (tiles * div_up(std::uint32_t(p.out_channels), t.planes_per_group) >= min_groups) break;
    const std::uint32_t shared = limits.maxComputeSharedMemorySize / 4;
    t.split = std::max(1u, std::min({std::uint32_t(p.channels), invocations / out_threads,
                                     shared / (out_threads * t.planes_per_group * rows_per_thread)}));
  }
  if (t.split > 1) t.shared_floats = t.invocations() * t.planes_per_group * rows_per_thread;
  return t;
}

class VulkanXCorr final : public CrossCorrelation {
 public:
  VulkanXCorr(VulkanDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) override;

 private:
  VulkanDevice& device_;
  XCorrPush push_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Grid grid_;
};

VulkanXCorr::VulkanXCorr(VulkanDevice& device, const Spec& spec) : CrossCorrelation(spec), device_(device) {
  const reference::XCorrPlan& plan = spec.plan;
  const reference::TensorShape ts = plan.template_shape(), os = plan.output_shape();
  const Tiling t = choose_tiling(plan, device.limits(), device.info().software ? min_groups_software : min_groups_gpu);
  push_.channels = std::uint32_t(plan.channels);
  push_.out_channels = std::uint32_t(os.channels);
  push_.search_h = std::uint32_t(plan.search_height);
  push_.search_w = std::uint32_t(plan.search_width);
  push_.out_h = std::uint32_t(os.height);
  push_.out_w = std::uint32_t(os.width);
  push_.tiles_x = t.tiles_x;
  push_.tiles_per_plane = t.tiles_x * t.tiles_y;
  push_.plane_groups = div_up(std::uint32_t(os.channels), t.planes_per_group);
  const std::uint64_t groups = std::uint64_t(push_.tiles_per_plane) * std::uint64_t(os.count) * push_.plane_groups;
  if (groups >= (std::uint64_t(1) << 32))
    throw Error(ErrorKind::invalid_argument, "cross-correlation: " + to_string(os) + " outputs need too many workgroups");
  push_.groups = std::uint32_t(groups);
  push_.template_map_floats = plan.shared_template ? 0u : std::uint32_t(ts.channels * ts.height * ts.width);

  std::array<std::uint32_t, AQV_XCORR_SPEC_COUNT> k{};
  k[AQV_XCORR_SPEC_LOCAL_SIZE] = t.invocations();
  k[AQV_XCORR_SPEC_MODE] = plan.mode == reference::XCorrMode::up_channel ? AQV_XCORR_MODE_UP_CHANNEL : AQV_XCORR_MODE_DEPTHWISE;
  k[AQV_XCORR_SPEC_TEMPLATE_H] = std::uint32_t(plan.template_height);
  k[AQV_XCORR_SPEC_TEMPLATE_W] = std::uint32_t(plan.template_width);
  k[AQV_XCORR_SPEC_TILE_W] = t.tile_w;
  k[AQV_XCORR_SPEC_TILE_ROWS] = t.tile_rows;
  k[AQV_XCORR_SPEC_PLANES_PER_GROUP] = t.planes_per_group;
  k[AQV_XCORR_SPEC_SPLIT] = t.split;
  k[AQV_XCORR_SPEC_SHARED_FLOATS] = t.shared_floats;
  pipeline_ = device.pipeline("xcorr", k);
  grid_ = device.grid(groups, 1);
}

void VulkanXCorr::record(Stream& stream, const DeviceTensor& templ, const DeviceTensor& search, DeviceTensor& out) {
  VulkanStream& s = device_.stream_of(stream);
  const VkDescriptorSet set = s.descriptor_set();
  const std::array<BufferBinding, 3> buffers{{{AQV_XCORR_BINDING_TEMPLATE, device_.tensor_of(templ, "cross-correlation template").buffer.handle()},
                                              {AQV_XCORR_BINDING_SEARCH, device_.tensor_of(search, "cross-correlation search map").buffer.handle()},
                                              {AQV_XCORR_BINDING_OUTPUT, device_.tensor_of(out, "cross-correlation output").buffer.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  s.dispatch(plan().mode == reference::XCorrMode::up_channel ? "xcorr_up_channel" : "xcorr_depthwise", pipeline_, set,
             push_, grid_);
}

}  // namespace

std::unique_ptr<CrossCorrelation> make(VulkanDevice& device, const CrossCorrelation::Spec& spec) {
  return std::make_unique<VulkanXCorr>(device, spec);
}

}  // namespace aquavis::vk
