// Area downscaling (the reduced-frame detection mode) on the Vulkan backend, byte for byte
// reference::downscale_area. One enqueue records one dispatch of kernels/vulkan/downscale_area.comp,
// one invocation per output word; the sizes and the factor travel as push constants, the channel count
// as a specialisation constant (kernels/common/downscale_abi.h). The integer mean needs no scratch
// buffer: the op owns only its pipeline.
#include <array>
#include <string>
#include <utility>

#include "aquavis/ops/downscale.hpp"
#include "downscale_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

AQV_VK_PUSH_STRUCT(DownscalePush, AQV_DOWNSCALE_PUSH)
static_assert(storage_bindings({AQV_DOWNSCALE_BINDING_INPUT, AQV_DOWNSCALE_BINDING_OUTPUT}));

class VulkanDownscale final : public Downscale {
 public:
  VulkanDownscale(VulkanDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;

 private:
  VulkanDevice& device_;
  DownscalePush push_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Grid grid_;
};

VulkanDownscale::VulkanDownscale(VulkanDevice& device, const Spec& spec) : Downscale(spec), device_(device) {
  const ImageDesc& input = input_desc();
  const ImageDesc& output = output_desc();
  // The shader indexes input bytes with 32-bit uints; descriptors cover whole buffers.
  const std::uint64_t limit = device.limits().maxStorageBufferRange;
  if (input.bytes() > limit)
    throw Error(ErrorKind::invalid_argument, "downscaling " + to_string(input) + " needs an input of " + std::to_string(input.bytes()) +
                                                 " bytes, more than this device's maxStorageBufferRange (" + std::to_string(limit) + ")");
  push_.width = std::uint32_t(input.width);
  push_.height = std::uint32_t(input.height);
  push_.pixels = push_.width * push_.height;
  push_.out_width = std::uint32_t(output.width);
  push_.out_height = std::uint32_t(output.height);
  push_.out_bytes = std::uint32_t(output.bytes());
  push_.items = (push_.out_bytes + 3u) / 4u;
  push_.factor = std::uint32_t(factor());
  const std::uint32_t local = device.local_size();
  std::array<std::uint32_t, AQV_DOWNSCALE_SPEC_COUNT> k{};
  k[AQV_DOWNSCALE_SPEC_LOCAL_SIZE] = local;
  k[AQV_DOWNSCALE_SPEC_CHANNELS] = std::uint32_t(input.channels);
  pipeline_ = device.pipeline("downscale_area", k);
  grid_ = device.grid(push_.items, local);
}

void VulkanDownscale::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  VulkanStream& s = device_.stream_of(stream);
  const VulkanImage& in = device_.image_of(src, "downscale input");
  const VulkanImage& out = device_.image_of(dst, "downscale output");

  const VkDescriptorSet set = s.descriptor_set();
  const std::array<std::pair<std::uint32_t, VkBuffer>, 2> buffers{{{AQV_DOWNSCALE_BINDING_INPUT, in.buffer.handle()},
                                                                   {AQV_DOWNSCALE_BINDING_OUTPUT, out.buffer.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  s.dispatch("downscale_area", pipeline_, set, push_, grid_);
}

}  // namespace

std::unique_ptr<Downscale> make(VulkanDevice& device, const Downscale::Spec& spec) {
  return std::make_unique<VulkanDownscale>(device, spec);
}

}  // namespace aquavis::vk
