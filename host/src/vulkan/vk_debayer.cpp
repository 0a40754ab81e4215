// Bilinear demosaicing on the Vulkan backend, byte for byte reference::debayer_bilinear. One enqueue
// records one dispatch of kernels/vulkan/debayer_bilinear.comp, one invocation per output word; the sizes
// and the layout's colour table travel as push constants (kernels/common/debayer_abi.h). Integers only,
// no scratch: the op owns only its pipeline.
#include <array>
#include <string>
#include <utility>

#include "aquavis/ops/debayer.hpp"
#include "debayer_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

AQV_VK_PUSH_STRUCT(DebayerPush, AQV_DEBAYER_PUSH)
static_assert(storage_bindings({AQV_DEBAYER_BINDING_INPUT, AQV_DEBAYER_BINDING_OUTPUT}));

class VulkanDebayer final : public Debayer {
 public:
  VulkanDebayer(VulkanDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;

 private:
  VulkanDevice& device_;
  DebayerPush push_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Grid grid_;
};

VulkanDebayer::VulkanDebayer(VulkanDevice& device, const Spec& spec) : Debayer(spec), device_(device) {
  const ImageDesc& output = output_desc();
  const std::uint64_t limit = device.limits().maxStorageBufferRange;
  if (output.bytes() > limit)
    throw Error(ErrorKind::invalid_argument, "debayering to " + to_string(output) + " needs an output of " + std::to_string(output.bytes()) +
                                                 " bytes, more than this device's maxStorageBufferRange (" + std::to_string(limit) + ")");
  push_.width = std::uint32_t(output.width);
  push_.height = std::uint32_t(output.height);
  push_.out_bytes = std::uint32_t(output.bytes());
  push_.items = (push_.out_bytes + 3u) / 4u;
  push_.table = reference::bayer_table(pattern());
  const std::uint32_t local = device.local_size();
  std::array<std::uint32_t, AQV_DEBAYER_SPEC_COUNT> k{};
  k[AQV_DEBAYER_SPEC_LOCAL_SIZE] = local;
  pipeline_ = device.pipeline("debayer_bilinear", k);
  grid_ = device.grid(push_.items, local);
}

void VulkanDebayer::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  VulkanStream& s = device_.stream_of(stream);
  const VulkanImage& in = device_.image_of(src, "debayer input");
  const VulkanImage& out = device_.image_of(dst, "debayer output");
  const VkDescriptorSet set = s.descriptor_set();
  const std::array<BufferBinding, 2> buffers{{{AQV_DEBAYER_BINDING_INPUT, in.buffer.handle()},
                                              {AQV_DEBAYER_BINDING_OUTPUT, out.buffer.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  s.dispatch("debayer_bilinear", pipeline_, set, push_, grid_);
}

}  // namespace

std::unique_ptr<Debayer> make(VulkanDevice& device, const Debayer::Spec& spec) {
  return std::make_unique<VulkanDebayer>(device, spec);
}

}  // namespace aquavis::vk
