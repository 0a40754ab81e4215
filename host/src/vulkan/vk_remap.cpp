// Bilinear remapping (stereo rectification) on the Vulkan backend, byte for byte
// reference::remap_bilinear. The maps go to two device-local buffers once, when the op is made (one
// uint per pixel holding the int16 x and y, and the uint16 fractional indices two to a word); one enqueue
// records one dispatch of kernels/vulkan/remap_bilinear.comp, one invocation per output word. The sizes
// travel as push constants, the channel count as a specialisation constant (kernels/common/remap_abi.h).
#include <array>
#include <cstring>
#include <string>
#include <utility>

#include "aquavis/ops/remap.hpp"
#include "remap_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

AQV_VK_PUSH_STRUCT(RemapPush, AQV_REMAP_PUSH)
static_assert(storage_bindings({AQV_REMAP_BINDING_INPUT, AQV_REMAP_BINDING_XY, AQV_REMAP_BINDING_FRAC, AQV_REMAP_BINDING_OUTPUT}));

constexpr VkBufferUsageFlags map_usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

class VulkanRemap final : public Remap {
 public:
  VulkanRemap(VulkanDevice& device, const Spec& spec);
  ~VulkanRemap() override { device_.wait_idle(); }  // submitted work may still read the maps

 protected:
  void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;

 private:
  Buffer upload(const void* data, VkDeviceSize bytes);
  VulkanDevice& device_;
  RemapPush push_;
  Buffer xy_, frac_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Grid grid_;
};

Buffer VulkanRemap::upload(const void* data, VkDeviceSize bytes) {
  const VkDeviceSize padded = (bytes + 3) / 4 * 4;  // the shader reads whole words
  Buffer buffer(device_, padded, map_usage, MemoryUse::device);
  Buffer staging(device_, padded, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::staging);
  std::memset(staging.mapped(), 0, std::size_t(padded));
  std::memcpy(staging.mapped(), data, std::size_t(bytes));
  device_.run_now([&](VkCommandBuffer cmd) {
    const VkBufferCopy region{0, 0, padded};
    vkCmdCopyBuffer(cmd, staging.handle(), buffer.handle(), 1, &region);
  });
  return buffer;
}

VulkanRemap::VulkanRemap(VulkanDevice& device, const Spec& spec) : Remap(spec), device_(device) {
  const ImageDesc& input = input_desc();
  const ImageDesc& output = output_desc();
  // The shader indexes bytes with 32-bit uints; descriptors cover whole buffers.
  const std::uint64_t limit = device.limits().maxStorageBufferRange;
  const std::uint64_t xy_bytes = 4 * std::uint64_t(output.pixels());
  if (input.bytes() > limit || output.bytes() > limit || xy_bytes > limit)
    throw Error(ErrorKind::invalid_argument, "remapping " + to_string(input) + " -> " + to_string(output) +
                                                 " needs buffers larger than this device's maxStorageBufferRange (" + std::to_string(limit) + ")");
  // int16 pairs in host order are the uint words the shader splits (little-endian, as every Vulkan host here).
  xy_ = upload(spec.maps.xy.data(), xy_bytes);
  frac_ = upload(spec.maps.frac.data(), 2 * std::uint64_t(output.pixels()));
  push_.in_width = std::uint32_t(input.width);
  push_.in_height = std::uint32_t(input.height);
  push_.out_bytes = std::uint32_t(output.bytes());
  push_.items = (push_.out_bytes + 3u) / 4u;
  const std::uint32_t local = device.local_size();
  std::array<std::uint32_t, AQV_REMAP_SPEC_COUNT> k{};
  k[AQV_REMAP_SPEC_LOCAL_SIZE] = local;
  k[AQV_REMAP_SPEC_CHANNELS] = std::uint32_t(input.channels);
  pipeline_ = device.pipeline("remap_bilinear", k);
  grid_ = device.grid(push_.items, local);
}

void VulkanRemap::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  VulkanStream& s = device_.stream_of(stream);
  const VulkanImage& in = device_.image_of(src, "remap input");
  const VulkanImage& out = device_.image_of(dst, "remap output");
  const VkDescriptorSet set = s.descriptor_set();
  const std::array<BufferBinding, 4> buffers{{{AQV_REMAP_BINDING_INPUT, in.buffer.handle()},
                                              {AQV_REMAP_BINDING_XY, xy_.handle()},
                                              {AQV_REMAP_BINDING_FRAC, frac_.handle()},
                                              {AQV_REMAP_BINDING_OUTPUT, out.buffer.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  s.dispatch("remap_bilinear", pipeline_, set, push_, grid_);
}

}  // namespace

std::unique_ptr<Remap> make(VulkanDevice& device, const Remap::Spec& spec) { return std::make_unique<VulkanRemap>(device, spec); }

}  // namespace aquavis::vk
