// Area downscaling (the reduced-frame detection mode) on the Vulkan backend, byte for byte
// reference::downscale_area. One enqueue records one dispatch of kernels/vulkan/downscale_area.comp,
// one invocation per output word; the sizes and the factor travel as push constants, the channel count
// as a specialisation constant. The integer mean needs no scratch buffer: the op owns only its pipeline.
#include <array>
#include <bit>
#include <string>
#include <utility>

#include "aquavis/reference/downscale.hpp"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

// The `Push` block of downscale_area.comp over the 80 bytes of PushConstants.
struct DownscalePush {
  std::uint32_t width = 0, height = 0, pixels = 0, items = 0;
  std::uint32_t out_width = 0, out_height = 0, out_bytes = 0, factor = 0;
  std::uint32_t reserved[12] = {};
};
static_assert(sizeof(DownscalePush) == sizeof(PushConstants));

class VulkanDownscale final : public Downscale {
 public:
  VulkanDownscale(VulkanDevice& device, const ImageDesc& input, int factor);
  void enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;
  ImageDesc input_desc() const override { return input_; }
  ImageDesc output_desc() const override { return output_; }

 private:
  VulkanDevice& device_;
  ImageDesc input_, output_;
  DownscalePush push_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Grid grid_;
};

VulkanDownscale::VulkanDownscale(VulkanDevice& device, const ImageDesc& input, int factor)
    : device_(device), input_(input), output_(reference::downscaled_desc(input, factor)) {
  // The shader indexes input bytes with 32-bit uints; descriptors cover whole buffers.
  const std::uint64_t limit = device.limits().maxStorageBufferRange;
  if (input.bytes() > limit)
    throw Error(ErrorKind::invalid_argument, "downscaling " + to_string(input) + " needs an input of " + std::to_string(input.bytes()) +
                                                 " bytes, more than this device's maxStorageBufferRange (" + std::to_string(limit) + ")");
  push_.width = std::uint32_t(input.width);
  push_.height = std::uint32_t(input.height);
  push_.pixels = push_.width * push_.height;
  push_.out_width = std::uint32_t(output_.width);
  push_.out_height = std::uint32_t(output_.height);
  push_.out_bytes = std::uint32_t(output_.bytes());
  push_.items = (push_.out_bytes + 3u) / 4u;
  push_.factor = std::uint32_t(factor);
  const std::uint32_t local = device.local_size();
  SpecConstants k{};
  k[spec_local_size] = local;
  k[spec_channels] = std::uint32_t(input.channels);
  pipeline_ = device.pipeline("downscale_area", k);
  grid_ = device.grid(push_.items, local);
}

void VulkanDownscale::enqueue(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  VulkanStream& s = device_.stream_of(stream);
  if (!(src.desc() == input_) || !(dst.desc() == output_))
    throw Error(ErrorKind::invalid_argument, "downscale planned for " + to_string(input_) + " -> " + to_string(output_) + " got " +
                                                 to_string(src.desc()) + " -> " + to_string(dst.desc()));
  const VulkanImage& in = device_.image_of(src, "downscale input");
  const VulkanImage& out = device_.image_of(dst, "downscale output");

  const VkDescriptorSet set = s.descriptor_set();
  const std::array<std::pair<std::uint32_t, VkBuffer>, 2> buffers{{{binding_input, in.buffer.handle()},
                                                                   {binding_output, out.buffer.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  s.dispatch("downscale_area", pipeline_, set, std::bit_cast<PushConstants>(push_), grid_);
}

}  // namespace

std::unique_ptr<Downscale> make_downscale(VulkanDevice& device, const ImageDesc& input, int factor) {
  return std::make_unique<VulkanDownscale>(device, input, factor);
}

}  // namespace aquavis::vk
