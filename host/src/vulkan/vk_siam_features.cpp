// The Siamese tracker's feature maps on the Vulkan backend (SiamFeatures; reference::siam::crop_features).
// One enqueue records, in the stream's command buffer: the copy of the call's crop windows (4 int32 each,
// written into the stream's staging arena at once) into a small device buffer owned by the op, then one
// dispatch of kernels/vulkan/siam_features.comp (one workgroup per 4 x 4 cells of a crop) writing the
// first crops.size() maps of the output tensor. The fill colour and the sizes travel as push constants.
// The stream's barrier before every command orders a later enqueue's crop copy after this dispatch.
#include <array>
#include <bit>
#include <cstring>
#include <string>
#include <utility>

#include "aquavis/ops/siam_features.hpp"
#include "siam_constants.h"
#include "siam_features_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

// The kernel's bindings, constants and push block: kernels/common/siam_features_abi.h.
AQV_VK_PUSH_STRUCT(SiamFeaturesPush, AQV_SIAM_FEATURES_PUSH)
static_assert(storage_bindings({AQV_SIAM_FEATURES_BINDING_FRAME, AQV_SIAM_FEATURES_BINDING_CROPS, AQV_SIAM_FEATURES_BINDING_MAPS}));

// siam_features.comp's tile of cells per workgroup and its workgroup size (one invocation per cell row).
constexpr std::uint32_t tile_cells = AQV_SIAM_FEATURES_TILE_CELLS;
constexpr std::uint32_t workgroup_size = AQV_SIAM_FEATURES_LOCAL_SIZE;
static_assert(workgroup_size == tile_cells * tile_cells * AQV_SIAM_CELL);
constexpr std::uint32_t crop_words = 4;

class VulkanSiamFeatures final : public SiamFeatures {
 public:
  VulkanSiamFeatures(VulkanDevice& device, const Spec& spec);
  ~VulkanSiamFeatures() override { device_.wait_idle(); }  // submitted work may still read the crop buffer
  VulkanSiamFeatures(const VulkanSiamFeatures&) = delete;
  VulkanSiamFeatures& operator=(const VulkanSiamFeatures&) = delete;

 protected:
  void record(Stream& stream, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
              reference::siam::FillColour fill, DeviceTensor& out) override;

 private:
  VulkanDevice& device_;
  Buffer crops_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  SiamFeaturesPush push_;
};

VulkanSiamFeatures::VulkanSiamFeatures(VulkanDevice& device, const Spec& spec) : SiamFeatures(spec), device_(device) {
  const ImageDesc& frame = spec.frame;
  const int cells = spec.cells, max_crops = spec.max_crops;
  // The shader indexes the frame's bytes with 32-bit uints; descriptors cover whole buffers.
  const std::uint64_t limit = device.limits().maxStorageBufferRange;
  if (frame.bytes() > limit || std::uint64_t(frame.bytes()) >= (std::uint64_t(1) << 32))
    throw Error(ErrorKind::invalid_argument, "siam features of " + to_string(frame) + " frames need " + std::to_string(frame.bytes()) +
                                                 " bytes, more than this device's maxStorageBufferRange (" + std::to_string(limit) + ")");
  if (device.limits().maxComputeWorkGroupInvocations < workgroup_size || device.limits().maxComputeWorkGroupSize[0] < workgroup_size)
    throw Error(ErrorKind::device, "siam features need workgroups of " + std::to_string(workgroup_size) + " invocations");
  crops_ = Buffer(device, 4 * VkDeviceSize(crop_words) * VkDeviceSize(max_crops),
                  VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::device);
  push_.width = std::uint32_t(frame.width);
  push_.height = std::uint32_t(frame.height);
  push_.cells = std::uint32_t(cells);
  push_.tiles_x = (push_.cells + tile_cells - 1) / tile_cells;
  push_.tiles_per_crop = push_.tiles_x * push_.tiles_x;
  std::array<std::uint32_t, AQV_SIAM_FEATURES_SPEC_COUNT> k{};
  k[AQV_SIAM_FEATURES_SPEC_LOCAL_SIZE] = workgroup_size;  // fixed in the shader; part of the pipeline key only
  k[AQV_SIAM_FEATURES_SPEC_CHANNELS] = std::uint32_t(frame.channels);
  pipeline_ = device.pipeline("siam_features", k);
}

void VulkanSiamFeatures::record(Stream& stream, const DeviceImage& frame, const std::vector<reference::siam::CropWindow>& crops,
                                reference::siam::FillColour fill, DeviceTensor& out) {
  VulkanStream& s = device_.stream_of(stream);
  const VkBuffer frame_buffer = device_.image_of(frame, "siam features frame").buffer.handle();
  const VkBuffer maps = device_.tensor_of(out, "siam features output").buffer.handle();

  const VkDeviceSize bytes = 4 * VkDeviceSize(crop_words) * crops.size();
  const VulkanStream::StagingSlice slice = s.stage(bytes);
  auto* w = reinterpret_cast<std::int32_t*>(slice.data);
  for (const reference::siam::CropWindow& c : crops) {
    *w++ = c.x0;
    *w++ = c.y0;
    *w++ = c.step_x;
    *w++ = c.step_y;
  }
  s.copy("siam_crops_upload", slice.buffer, slice.offset, crops_.handle(), 0, bytes);

  const VkDescriptorSet set = s.descriptor_set();
  const std::array<BufferBinding, 3> buffers{{{AQV_SIAM_FEATURES_BINDING_FRAME, frame_buffer},
                                              {AQV_SIAM_FEATURES_BINDING_CROPS, crops_.handle()},
                                              {AQV_SIAM_FEATURES_BINDING_MAPS, maps}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  SiamFeaturesPush p = push_;
  p.groups = p.tiles_per_crop * std::uint32_t(crops.size());
  p.fill_b = fill[0];
  p.fill_g = fill[1];
  p.fill_r = fill[2];
  s.dispatch("siam_features", pipeline_, set, p, device_.grid(p.groups, 1));
}

}  // namespace

std::unique_ptr<SiamFeatures> make(VulkanDevice& device, const SiamFeatures::Spec& spec) {
  return std::make_unique<VulkanSiamFeatures>(device, spec);
}

}  // namespace aquavis::vk
