// Grouped 2-D convolution on the Vulkan backend (Conv2d; reference::conv2d). One enqueue records one
// dispatch of kernels/vulkan/conv2d.comp reading the input, weight, bias (and residual) tensors and
// writing the output tensor: one invocation per 4 or 8 outputs along a row (VEC4S) for PLANES output
// channels of one group, flattened over (map, channel block, row, x chunk) into 1-D workgroups of the
// device's local size. The kernel side, stride, activation, residual flag, PLANES and VEC4S are chosen
// here once per plan and baked into the pipeline as specialisation constants (so the tap loops have
// fixed bounds and the row window lives in registers); the sizes travel as push constants. Without a
// residual the input buffer fills the residual binding and the kernel (RESIDUAL = 0) never reads it.
#include <array>
#include <cstdint>
#include <string>

#include "aquavis/ops/conv2d.hpp"
#include "conv2d_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

// The kernel's bindings, constants and push block: kernels/common/conv2d_abi.h.
AQV_VK_PUSH_STRUCT(Conv2dPush, AQV_CONV2D_PUSH)
static_assert(storage_bindings({AQV_CONV2D_BINDING_INPUT, AQV_CONV2D_BINDING_WEIGHTS, AQV_CONV2D_BINDING_BIAS,
                                AQV_CONV2D_BINDING_RESIDUAL, AQV_CONV2D_BINDING_OUTPUT}));

// Output channels per invocation (PLANES): each input read then feeds PLANES multiply-adds per tap. At
// most 8, and a divisor of the group's output channels so that a block never straddles two groups. On
// lavapipe (2 threads) 8 planes ran pointwise_96to96 (16 x 16) 1.8x and pointwise_24to88 1.5x faster than 1.
// Outputs along x (VEC4S): 8 instead of 4 at stride 1 on rows of 8 or more: the row window grows by 4
// loads for 4 more outputs and each weight read feeds twice the outputs. On lavapipe (one thread) that
// ran the pointwise layers 1.25-1.35x faster (96to96 1.85 -> 1.39 ms); at stride 2 and 3 the window grows
// by 8 or 12 loads per 4 outputs and depthwise_96_5x5_s2 / dense_7x7_s3 ran 1.3x slower, hence stride 1.
// A GPU needs many invocations rather than fewer reads, so outputs are only grouped while enough
// invocations remain.
constexpr std::uint32_t max_planes = 8;
constexpr std::uint64_t min_items_software = 2;
constexpr std::uint64_t min_items_gpu = 16384;

std::uint32_t div_up(std::uint32_t a, std::uint32_t b) { return (a + b - 1) / b; }

class VulkanConv2d final : public Conv2d {
 public:
  VulkanConv2d(VulkanDevice& device, const Spec& spec);

 protected:
  void record(Stream& stream, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias,
              DeviceTensor& out, const DeviceTensor* residual) override;

 private:
  VulkanDevice& device_;
  Conv2dPush push_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Grid grid_;
};

VulkanConv2d::VulkanConv2d(VulkanDevice& device, const Spec& spec) : Conv2d(spec), device_(device) {
  const reference::Conv2dPlan& p = spec.plan;
  const reference::TensorShape os = p.output_shape();
  const std::uint32_t group_out = std::uint32_t(p.out_channels / p.groups);
  const std::uint64_t min_items = device.info().software ? min_items_software : min_items_gpu;
  const std::uint64_t maps_rows = std::uint64_t(os.count) * std::uint64_t(os.height);
  const bool wide = p.stride == 1 && os.width >= 8 &&
                    maps_rows * div_up(std::uint32_t(os.width), 8) * std::uint32_t(os.channels) >= min_items;
  const std::uint32_t vec4s = wide ? 2 : 1;
  const std::uint32_t chunks_x = div_up(std::uint32_t(os.width), 4 * vec4s);
  const std::uint64_t rows = maps_rows * chunks_x;
  std::uint32_t planes = max_planes;
  while (planes > 1 && (group_out % planes != 0 || rows * (std::uint32_t(os.channels) / planes) < min_items)) planes /= 2;
  const std::uint64_t items = rows * (std::uint32_t(os.channels) / planes);
  const std::uint32_t local = device.local_size();
  const VkPhysicalDeviceLimits& l = device.limits();
  if (items >= (std::uint64_t(1) << 32) ||
      (items + local - 1) / local > std::uint64_t(l.maxComputeWorkGroupCount[0]) * l.maxComputeWorkGroupCount[1])
    throw Error(ErrorKind::invalid_argument, "conv2d: " + to_string(os) + " outputs need too many workgroups");

  push_.in_channels = std::uint32_t(p.in_channels);
  push_.out_channels = std::uint32_t(p.out_channels);
  push_.in_h = std::uint32_t(p.in_height);
  push_.in_w = std::uint32_t(p.in_width);
  push_.out_h = std::uint32_t(os.height);
  push_.out_w = std::uint32_t(os.width);
  push_.group_in = std::uint32_t(p.in_channels / p.groups);
  push_.group_out = group_out;
  push_.pad = p.pad;
  push_.chunks_x = chunks_x;
  push_.blocks = std::uint32_t(os.channels) / planes;
  push_.items = std::uint32_t(items);

  std::array<std::uint32_t, AQV_CONV2D_SPEC_COUNT> k{};
  k[AQV_CONV2D_SPEC_LOCAL_SIZE] = local;
  k[AQV_CONV2D_SPEC_KERNEL] = std::uint32_t(p.kernel);
  k[AQV_CONV2D_SPEC_STRIDE] = std::uint32_t(p.stride);
  k[AQV_CONV2D_SPEC_ACTIVATION] = std::uint32_t(p.activation);
  k[AQV_CONV2D_SPEC_RESIDUAL] = p.residual ? 1u : 0u;
  k[AQV_CONV2D_SPEC_PLANES] = planes;
  k[AQV_CONV2D_SPEC_VEC4S] = vec4s;
  pipeline_ = device.pipeline("conv2d", k);
  grid_ = device.grid(items, local);
}

void VulkanConv2d::record(Stream& stream, const DeviceTensor& input, const DeviceTensor& weights, const DeviceTensor& bias,
                          DeviceTensor& out, const DeviceTensor* residual) {
  VulkanStream& s = device_.stream_of(stream);
  const VkDescriptorSet set = s.descriptor_set();
  const VkBuffer in = device_.tensor_of(input, "conv2d input").buffer.handle();
  const std::array<BufferBinding, 5> buffers{
      {{AQV_CONV2D_BINDING_INPUT, in},
       {AQV_CONV2D_BINDING_WEIGHTS, device_.tensor_of(weights, "conv2d weights").buffer.handle()},
       {AQV_CONV2D_BINDING_BIAS, device_.tensor_of(bias, "conv2d bias").buffer.handle()},
       {AQV_CONV2D_BINDING_RESIDUAL, residual ? device_.tensor_of(*residual, "conv2d residual").buffer.handle() : in},
       {AQV_CONV2D_BINDING_OUTPUT, device_.tensor_of(out, "conv2d output").buffer.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  s.dispatch("conv2d", pipeline_, set, push_, grid_);
}

}  // namespace

std::unique_ptr<Conv2d> make(VulkanDevice& device, const Conv2d::Spec& spec) {
  return std::make_unique<VulkanConv2d>(device, spec);
}

}  // namespace aquavis::vk
