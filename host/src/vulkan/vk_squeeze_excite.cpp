// Squeeze-excite on the Vulkan backend (SqueezeExcite; reference::squeeze_excite). One enqueue records
// two dispatches with one descriptor set:
//  1. kernels/vulkan/squeeze_excite_gates.comp, one workgroup per map: channel means, the two fully
//     connected layers and the gate activation, into a [count][channels] gate tensor owned by the op;
//  2. kernels/vulkan/squeeze_excite_apply.comp, one invocation per element: out = after(in x gate).
// The stream's barrier before every command makes dispatch 1's gates visible to dispatch 2, and orders a
// later enqueue's dispatch 1 after this one's reads. The activations and the gate kernel's lanes per
// channel are specialisation constants; the sizes travel as push constants.
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <memory>
#include <string>

#include "aquavis/ops/squeeze_excite.hpp"
#include "squeeze_excite_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

// The kernels' bindings, constants and push block: kernels/common/squeeze_excite_abi.h.
AQV_VK_PUSH_STRUCT(SqueezeExcitePush, AQV_SE_PUSH)
static_assert(storage_bindings({AQV_SE_BINDING_INPUT, AQV_SE_BINDING_FC1, AQV_SE_BINDING_FC1_BIAS, AQV_SE_BINDING_FC2,
                                AQV_SE_BINDING_FC2_BIAS, AQV_SE_BINDING_GATES, AQV_SE_BINDING_OUTPUT}));

constexpr std::uint32_t max_gate_invocations = 256;

class VulkanSqueezeExcite final : public SqueezeExcite {
 public:
  VulkanSqueezeExcite(VulkanDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias,
              const DeviceTensor& fc2, const DeviceTensor& fc2_bias, DeviceTensor& out) override;

 private:
  VulkanDevice& device_;
  std::unique_ptr<DeviceTensor> gates_;  // [count][channels]; its destructor waits for the queue
  SqueezeExcitePush push_;
  VkPipeline gates_pipeline_ = VK_NULL_HANDLE, apply_pipeline_ = VK_NULL_HANDLE;
  Grid gates_grid_, apply_grid_;
};

VulkanSqueezeExcite::VulkanSqueezeExcite(VulkanDevice& device, const Spec& spec) : SqueezeExcite(spec), device_(device) {
  const reference::SqueezeExcitePlan& p = spec.plan;
  const reference::TensorShape is = p.input_shape();
  const std::uint64_t elements = std::uint64_t(is.elements());
  if (elements >= (std::uint64_t(1) << 32))
    throw Error(ErrorKind::invalid_argument, "squeeze-excite: " + to_string(is) + " maps are too large for 32-bit indices");
  push_.count = std::uint32_t(p.count);
  push_.channels = std::uint32_t(p.channels);
  push_.hidden = std::uint32_t(p.hidden);
  push_.plane = std::uint32_t(p.height * p.width);
  push_.elements = std::uint32_t(elements);

  // Gates: a power-of-two workgroup; as many lanes per channel sum as fill it when the channels are few
  // (16 channels of 64 x 64: 16 lanes each), but no more lanes than a channel has elements.
  const VkPhysicalDeviceLimits& l = device.limits();
  const std::uint32_t gate_local =
      std::bit_floor(std::min({max_gate_invocations, l.maxComputeWorkGroupInvocations, l.maxComputeWorkGroupSize[0]}));
  const std::uint32_t lanes = std::max(1u, std::min(std::bit_floor(gate_local / std::min(gate_local, push_.channels)),
                                                    std::bit_floor(push_.plane)));
  const std::uint32_t local = device.local_size();
  const auto grid = [&](std::uint64_t items, std::uint32_t size) {
    if ((items + size - 1) / size > std::uint64_t(l.maxComputeWorkGroupCount[0]) * l.maxComputeWorkGroupCount[1])
      throw Error(ErrorKind::invalid_argument, "squeeze-excite: " + to_string(is) + " maps need too many workgroups");
    return device.grid(items, size);
  };
  gates_grid_ = grid(push_.count, 1);
  apply_grid_ = grid(elements, local);

  std::array<std::uint32_t, AQV_SE_SPEC_COUNT> k{};
  k[AQV_SE_SPEC_LOCAL_SIZE] = gate_local;
  k[AQV_SE_SPEC_LANES] = lanes;
  k[AQV_SE_SPEC_GATE] = std::uint32_t(p.gate);
  gates_pipeline_ = device.pipeline("squeeze_excite_gates", k);
  k = {};
  k[AQV_SE_SPEC_LOCAL_SIZE] = local;
  k[AQV_SE_SPEC_AFTER] = std::uint32_t(p.after);
  apply_pipeline_ = device.pipeline("squeeze_excite_apply", k);
  gates_ = device.create_tensor({p.count, p.channels, 1, 1});
}

void VulkanSqueezeExcite::record(Stream& stream, const DeviceTensor& input, const DeviceTensor& fc1, const DeviceTensor& fc1_bias,
                                 const DeviceTensor& fc2, const DeviceTensor& fc2_bias, DeviceTensor& out) {
  VulkanStream& s = device_.stream_of(stream);
  const VkDescriptorSet set = s.descriptor_set();
  const std::array<BufferBinding, 7> buffers{
      {{AQV_SE_BINDING_INPUT, device_.tensor_of(input, "squeeze-excite input").buffer.handle()},
       {AQV_SE_BINDING_FC1, device_.tensor_of(fc1, "squeeze-excite fc1").buffer.handle()},
       {AQV_SE_BINDING_FC1_BIAS, device_.tensor_of(fc1_bias, "squeeze-excite fc1 bias").buffer.handle()},
       {AQV_SE_BINDING_FC2, device_.tensor_of(fc2, "squeeze-excite fc2").buffer.handle()},
       {AQV_SE_BINDING_FC2_BIAS, device_.tensor_of(fc2_bias, "squeeze-excite fc2 bias").buffer.handle()},
       {AQV_SE_BINDING_GATES, device_.tensor_of(*gates_, "squeeze-excite gates").buffer.handle()},
       {AQV_SE_BINDING_OUTPUT, device_.tensor_of(out, "squeeze-excite output").buffer.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  s.dispatch("squeeze_excite_gates", gates_pipeline_, set, push_, gates_grid_);
  s.dispatch("squeeze_excite_apply", apply_pipeline_, set, push_, apply_grid_);
}

}  // namespace

std::unique_ptr<SqueezeExcite> make(VulkanDevice& device, const SqueezeExcite::Spec& spec) {
  return std::make_unique<VulkanSqueezeExcite>(device, spec);
}

}  // namespace aquavis::vk
