// The background models (GMM / GBM moving-target detection) on the Vulkan backend, bit-identical to
// reference::background_update. The model's state planes live in three device buffers in the
// reference's layout (weight [k][i], variance [k][i], mean [k][c][i], floats, i = y*w + x), initialised
// on the device as reference::make_background_state initialises them, and never copied back per frame. One enqueue records one dispatch of
// kernels/vulkan/background_update.comp (one invocation per pixel) in the stream's command buffer; the
// frame's constants (reference::background_constants for frame frames_learned() + 1, computed on the
// host) travel as push constants, so that several frames can be recorded into one submission. The
// frame counter lives on the host and counts, like the reference, only frames that learn (alpha > 0).
// enqueue_read_state / write_state move the planes through the stream's staging arena.
#include <array>
#include <bit>
#include <cstring>
#include <string>
#include <utility>

#include "aquavis/ops/background_model.hpp"
#include "aquavis/reference/background.hpp"
#include "background_constants.h"
#include "background_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

// The kernel's bindings, constants and push block: kernels/common/background_abi.h.
AQV_VK_PUSH_STRUCT(BackgroundPush, AQV_BG_PUSH)
static_assert(storage_bindings({AQV_BG_BINDING_FRAME, AQV_BG_BINDING_MASK, AQV_BG_BINDING_WEIGHT, AQV_BG_BINDING_VARIANCE,
                                AQV_BG_BINDING_MEAN}));

constexpr VkBufferUsageFlags state_usage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

class VulkanBackgroundModel final : public BackgroundModel {
 public:
  VulkanBackgroundModel(VulkanDevice& device, const Spec& spec);
  ~VulkanBackgroundModel() override { device_.wait_idle(); }  // submitted work may still use the planes
  VulkanBackgroundModel(const VulkanBackgroundModel&) = delete;
  VulkanBackgroundModel& operator=(const VulkanBackgroundModel&) = delete;

  void enqueue_read_state(Stream& stream, reference::BackgroundState& state) override;
  long long frames_learned() const override { return frames_; }
  void restart_learning() override { frames_ = 0; }

 protected:
  void record(Stream& stream, const DeviceImage& frame, DeviceImage& mask) override;
  void record_write_state(Stream& stream, const reference::BackgroundState& state) override;
  // The rate is read from params() at every record(): nothing to do here.
  void apply_learning_rate(float) override {}

 private:
  std::size_t weight_floats() const { return std::size_t(components()) * pixels_; }
  std::size_t mean_floats() const { return std::size_t(components()) * std::size_t(frame_desc().channels) * pixels_; }

  VulkanDevice& device_;
  std::size_t pixels_ = 0;
  long long frames_ = 0;
  Buffer weight_, variance_, mean_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  Grid grid_;
};

VulkanBackgroundModel::VulkanBackgroundModel(VulkanDevice& device, const Spec& spec) : BackgroundModel(spec), device_(device) {
  const BackgroundParams& params = spec.params;
  const ImageDesc& frame = spec.frame;
  pixels_ = std::size_t(frame.width) * std::size_t(frame.height);

  // The shader indexes bytes and plane floats with 32-bit uints; descriptors cover whole buffers.
  const std::uint64_t largest_index = std::uint64_t(components()) * std::uint64_t(frame.channels) * pixels_;
  if (largest_index >= (std::uint64_t(1) << 32))
    throw Error(ErrorKind::invalid_argument, "a background model of " + to_string(frame) + " is too large for the Vulkan backend");
  const std::uint64_t mean_bytes = 4 * std::uint64_t(mean_floats());
  if (mean_bytes > device.limits().maxStorageBufferRange)
    throw Error(ErrorKind::invalid_argument, "a background model of " + to_string(frame) + " with " + std::to_string(components()) +
                                                 " components needs mean planes of " + std::to_string(mean_bytes) +
                                                 " bytes, more than this device's maxStorageBufferRange (" +
                                                 std::to_string(device.limits().maxStorageBufferRange) + ")");

  weight_ = Buffer(device, 4 * std::uint64_t(weight_floats()), state_usage, MemoryUse::device);
  variance_ = Buffer(device, 4 * std::uint64_t(weight_floats()), state_usage, MemoryUse::device);
  mean_ = Buffer(device, mean_bytes, state_usage, MemoryUse::device);
  // The initial model is reference::make_background_state's, which is the same for every pixel (free
  // components: weight 0, variance var0, mean 0): each plane is filled with the value the reference
  // gives a single pixel, so the planes follow the reference without a frame-sized upload.
  const reference::BackgroundState one = reference::make_background_state(params, ImageDesc{1, 1, frame.channels, PixelFormat::u8});
  device.run_now([&](VkCommandBuffer cmd) {
    auto fill = [&](const Buffer& b, const std::vector<float>& values) {
      const VkDeviceSize plane = 4 * VkDeviceSize(pixels_);
      for (std::size_t p = 0; p < values.size(); ++p)
        vkCmdFillBuffer(cmd, b.handle(), VkDeviceSize(p) * plane, plane, std::bit_cast<std::uint32_t>(values[p]));
    };
    fill(weight_, one.weight);
    fill(variance_, one.variance);
    fill(mean_, one.mean);
  });

  // Workgroups of a multiple of 4 invocations: the 4 pixels of a mask word share one.
  const std::uint32_t local = device.local_size() / 4u * 4u;
  if (local == 0) throw Error(ErrorKind::device, "the device's workgroups are too small for the background kernel");
  std::array<std::uint32_t, AQV_BG_SPEC_COUNT> k{};
  k[AQV_BG_SPEC_LOCAL_SIZE] = local;
  k[AQV_BG_SPEC_CHANNELS] = std::uint32_t(frame.channels);
  k[AQV_BG_SPEC_COMPONENTS] = std::uint32_t(components());
  k[AQV_BG_SPEC_METHOD] = params.method == BackgroundMethod::gmm ? AQV_BG_METHOD_GMM : AQV_BG_METHOD_GBM;
  k[AQV_BG_SPEC_SHADOWS] = params.shadows ? 1u : 0u;  // off: the shadow test is not in the pipeline
  pipeline_ = device.pipeline("background_update", k);
  grid_ = device.grid(pixels_, local);
}

void VulkanBackgroundModel::record(Stream& stream, const DeviceImage& frame, DeviceImage& mask) {
  VulkanStream& s = device_.stream_of(stream);
  const ImageDesc& desc = frame_desc();
  const VulkanImage& in = device_.image_of(frame, "background frame");
  const VulkanImage& out = device_.image_of(mask, "background mask");

  const reference::BackgroundConstants c = reference::background_constants(params(), desc.channels, frames_ + 1);
  BackgroundPush push;
  push.width = std::uint32_t(desc.width);
  push.height = std::uint32_t(desc.height);
  push.pixels = std::uint32_t(pixels_);
  push.items = std::uint32_t(pixels_);
  push.alpha = c.alpha;
  push.match2 = c.match2;
  push.ratio = c.ratio;
  push.var0 = c.var0;
  push.var_min = c.var_min;
  push.weight0 = c.weight0;
  push.foreground_factor = c.foreground_factor;
  push.shadow_tau = c.shadow_tau;
  push.shadow_label = std::uint32_t(c.shadow_label);

  const VkDescriptorSet set = s.descriptor_set();
  const std::array<std::pair<std::uint32_t, VkBuffer>, 5> buffers{{{AQV_BG_BINDING_FRAME, in.buffer.handle()},
                                                                   {AQV_BG_BINDING_MASK, out.buffer.handle()},
                                                                   {AQV_BG_BINDING_WEIGHT, weight_.handle()},
                                                                   {AQV_BG_BINDING_VARIANCE, variance_.handle()},
                                                                   {AQV_BG_BINDING_MEAN, mean_.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  s.dispatch("background_update", pipeline_, set, push, grid_);
  if (c.alpha > 0.0f) ++frames_;
}

void VulkanBackgroundModel::enqueue_read_state(Stream& stream, reference::BackgroundState& state) {
  VulkanStream& s = device_.stream_of(stream);
  reference::shape_background_state(state, frame_desc(), components(), frames_);
  auto read = [&](const Buffer& from, std::vector<float>& to) {
    const std::size_t bytes = to.size() * sizeof(float);
    const VulkanStream::StagingSlice slice = s.stage(bytes);
    s.copy("download", from.handle(), 0, slice.buffer, slice.offset, bytes);
    s.on_complete([dst = to.data(), data = slice.data, bytes] { std::memcpy(dst, data, bytes); }, true);
  };
  read(weight_, state.weight);
  read(variance_, state.variance);
  read(mean_, state.mean);
}

void VulkanBackgroundModel::record_write_state(Stream& stream, const reference::BackgroundState& state) {
  VulkanStream& s = device_.stream_of(stream);
  auto write = [&](const std::vector<float>& from, const Buffer& to) {
    const std::size_t bytes = from.size() * sizeof(float);
    const VulkanStream::StagingSlice slice = s.stage(bytes);
    std::memcpy(slice.data, from.data(), bytes);
    s.copy("upload", slice.buffer, slice.offset, to.handle(), 0, bytes);
  };
  write(state.weight, weight_);
  write(state.variance, variance_);
  write(state.mean, mean_);
  frames_ = state.frames;
}

}  // namespace

std::unique_ptr<BackgroundModel> make(VulkanDevice& device, const BackgroundModel::Spec& spec) {
  return std::make_unique<VulkanBackgroundModel>(device, spec);
}

}  // namespace aquavis::vk
