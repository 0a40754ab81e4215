// MSRCR on the Vulkan backend, bit-identical to reference::msrcr. One enqueue records, in the stream's
// command buffer (no submit here):
//   [fill histogram 0]  msrcr_load  P x box_columns  P x box_rows  msrcr_combine  [msrcr_bounds]
//   msrcr_output
// (kernels/vulkan/msrcr_*.comp; the bracketed steps only in balance mode). The plan's constants (box
// radii and weights per scale and pass, log tables, ranks) come from reference::plan_msrcr on the host;
// the tables are uploaded once, when the Msrcr is created.
//
// Work planes (floats) are padded to W4 x H4 (width and height rounded up to multiples of 4) so that
// every kernel moves 4 samples per vec4 access:
//   intensity [c][y][W4]  ->  column passes on [c][s][y][W4] planes (one invocation per 4 columns)
//   -> the last column pass stores transposed  ->  row passes on [c][s][x][H4] planes (one invocation
//   per 4 rows)  ->  combine reads the blurred planes [x][H4], writes retinex [c][x][H4]  ->  output.
// The box passes ping-pong between planes A and B (pass g of the 2P writes A when g is even, B when
// odd), so the blurred planes always end in B. enqueue_read_intermediates puts the planes back into
// the reference's [c][s][y][x] / [c][y][x] layouts on the host.
// Reads go through uniform texel buffer views when the planes fit maxTexelBufferElements (lavapipe
// turns storage-buffer loads into per-lane loops, texel fetches into plain gathers); writes always
// through storage buffers. Work planes belong to the Msrcr: enqueues of one Msrcr are ordered by the
// stream's barriers, so they may share them.
#include <algorithm>
#include <cstddef>
#include <cstring>
#include <utility>

#include "aquavis/ops/msrcr.hpp"
#include "aquavis/reference/msrcr.hpp"
#include "msrcr_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {

// MSRCR's bindings are the shared layout (vk_abi.hpp).
static_assert(AQV_MSRCR_BINDING_COUNT == layout_bindings);
static_assert(AQV_MSRCR_BINDING_TABLES_UNIFORM == layout_uniform_buffer);
static_assert(AQV_MSRCR_BINDING_INTENSITY_TEXELS == layout_first_texel_buffer);
static_assert(storage_bindings({AQV_MSRCR_BINDING_INPUT, AQV_MSRCR_BINDING_OUTPUT, AQV_MSRCR_BINDING_TABLES,
                                AQV_MSRCR_BINDING_INTENSITY, AQV_MSRCR_BINDING_PLANES_A, AQV_MSRCR_BINDING_PLANES_B,
                                AQV_MSRCR_BINDING_RETINEX, AQV_MSRCR_BINDING_HISTOGRAM, AQV_MSRCR_BINDING_BOUNDS}));


namespace {

// The kernels' bindings, constants, push block and tables layout: kernels/common/msrcr_abi.h.
AQV_VK_PUSH_STRUCT(MsrcrPush, AQV_MSRCR_PUSH)

// The `Tables` block of the shaders, bound both as a storage buffer (std430) and as a uniform buffer
// (std140): 16-byte structs and vec4 arrays have the same layout in both.
struct GpuBoxPass {
  std::int32_t radius;
  float end_weight;
  float inv_weight;
  std::int32_t reserved;
};
// Offsets into GpuTables::values.
constexpr std::size_t table_inv_cell = AQV_MSRCR_TABLE_INV_CELL;
constexpr std::size_t table_ln_cell = AQV_MSRCR_TABLE_LN_CELL;
constexpr std::size_t table_ln_pixel = AQV_MSRCR_TABLE_LN_PIXEL;
constexpr std::size_t table_ln_alpha_pixel = AQV_MSRCR_TABLE_LN_ALPHA_PIXEL;
constexpr std::size_t table_ln_sum = AQV_MSRCR_TABLE_LN_SUM;
struct GpuTables {
  GpuBoxPass box[AQV_MSRCR_TABLE_BOX_PASSES];  // [axis][s][pass]
  float values[4 * AQV_MSRCR_TABLE_VEC4S];
};
static_assert(sizeof(GpuBoxPass) == 16);
static_assert(offsetof(GpuTables, values) == 16 * AQV_MSRCR_TABLE_BOX_PASSES);
static_assert(sizeof(GpuTables) % 16 == 0 && sizeof(GpuTables) <= 16384);  // 16 KiB: every device's UBO range

// Buffers of the box passes, as their SRC / DST specialisation constants name them.
enum Planes : std::uint32_t { planes_intensity = AQV_MSRCR_PLANES_INTENSITY, planes_a = AQV_MSRCR_PLANES_A, planes_b = AQV_MSRCR_PLANES_B };
constexpr std::uint32_t other(std::uint32_t p) { return p == planes_a ? planes_b : planes_a; }

constexpr VkBufferUsageFlags work_usage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

// A uniform texel buffer view (RGBA32F or R32F) of (the start of) a buffer.
class TexelView {
 public:
  TexelView() = default;
  TexelView(VulkanDevice& device, const Buffer& buffer, VkFormat format, VkDeviceSize range) : device_(device.handle()) {
    VkBufferViewCreateInfo info{};
    info.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO;
    info.buffer = buffer.handle();
    info.format = format;
    info.offset = 0;
    info.range = range;
    AQV_VK_CHECK(vkCreateBufferView(device_, &info, nullptr, &view_));
  }
  ~TexelView() {
    if (view_ != VK_NULL_HANDLE) vkDestroyBufferView(device_, view_, nullptr);
  }
  TexelView(TexelView&& o) noexcept : device_(o.device_), view_(std::exchange(o.view_, VK_NULL_HANDLE)) {}
  TexelView& operator=(TexelView&& o) noexcept {
    std::swap(device_, o.device_);
    std::swap(view_, o.view_);
    return *this;
  }
  const VkBufferView* handle() const { return &view_; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  VkBufferView view_ = VK_NULL_HANDLE;
};

// The largest power of two <= 256 that the device allows as a workgroup (the bounds kernel's size).
std::uint32_t bounds_local_size(const VkPhysicalDeviceLimits& l) {
  const std::uint32_t limit = std::min({256u, l.maxComputeWorkGroupSize[0], l.maxComputeWorkGroupInvocations});
  std::uint32_t size = 1;
  while (size * 2 <= limit) size *= 2;
  return size;
}

class VulkanMsrcr final : public Msrcr {
 public:
  VulkanMsrcr(VulkanDevice& device, const Spec& spec);
  ~VulkanMsrcr() override { device_.wait_idle(); }  // submitted work may still use the work planes
  VulkanMsrcr(const VulkanMsrcr&) = delete;
  VulkanMsrcr& operator=(const VulkanMsrcr&) = delete;
  void enqueue_read_intermediates(Stream& stream, std::vector<float>& blurred, std::vector<float>& retinex,
                                  std::vector<std::uint32_t>& bounds) override;
  ImageDesc input_desc() const override { return plan_.input_desc(); }
  ImageDesc output_desc() const override { return plan_.output_desc(); }

 protected:
  void record(Stream& stream, const DeviceImage& src, DeviceImage& dst) override;

 private:
  struct BoxStep {
    VkPipeline pipeline = VK_NULL_HANDLE;
    const char* name = "";
    MsrcrPush push;
    Grid grid;
  };
  bool balance() const { return plan_.params.output == MsrcrOutput::balance; }
  void check_size(const char* what, std::uint64_t bytes) const;

  VulkanDevice& device_;
  reference::MsrcrPlan plan_;
  std::uint64_t pixels_ = 0;
  std::uint32_t padded_w_ = 0, padded_h_ = 0;  // plane dimensions, multiples of 4
  std::uint64_t plane_size_ = 0;               // floats per work plane
  Buffer tables_, intensity_, planes_a_, planes_b_, retinex_, histogram_, bounds_;
  // Texel views, after the buffers (destroyed first), in the order of their bindings
  // (AQV_MSRCR_BINDING_INTENSITY_TEXELS ..).
  TexelView intensity_texels_, a_texels_, b_texels_, intensity_scalars_, retinex_scalars_, bounds_scalars_;
  VkPipeline load_ = VK_NULL_HANDLE, combine_ = VK_NULL_HANDLE, bounds_kernel_ = VK_NULL_HANDLE, output_ = VK_NULL_HANDLE;
  std::vector<BoxStep> box_steps_;  // column passes, then row passes
  Grid load_grid_, combine_grid_, output_grid_;
  MsrcrPush push_;
  std::uint32_t out_words_ = 0;
  bool enqueued_ = false;
};

void VulkanMsrcr::check_size(const char* what, std::uint64_t bytes) const {
  const std::uint64_t limit = device_.limits().maxStorageBufferRange;
  if (bytes > limit)
    throw Error(ErrorKind::invalid_argument,
                "MSRCR of " + to_string(input_desc()) + " with " + std::to_string(plan_.scales()) + " scales needs " +
                    std::string(what) + " of " + std::to_string(bytes) + " bytes, more than this device's maxStorageBufferRange (" +
                    std::to_string(limit) + "); use a smaller image or fewer scales");
}

VulkanMsrcr::VulkanMsrcr(VulkanDevice& device, const Spec& spec) : device_(device) {
  const ImageDesc& input = spec.input;
  plan_ = reference::plan_msrcr(spec.params, input.width, input.height, input.channels);
  const std::uint32_t w = std::uint32_t(plan_.width), h = std::uint32_t(plan_.height);
  const std::uint32_t C = std::uint32_t(plan_.out_channels), S = std::uint32_t(plan_.scales());
  const std::uint32_t P = std::uint32_t(plan_.params.box_passes);
  pixels_ = std::uint64_t(w) * h;
  padded_w_ = (w + 3u) / 4u * 4u;
  padded_h_ = (h + 3u) / 4u * 4u;
  plane_size_ = std::uint64_t(padded_w_) * padded_h_;
  if (plane_size_ >= (std::uint64_t(1) << 32)) throw Error(ErrorKind::invalid_argument, "MSRCR image too large for the Vulkan backend");
  // The shaders index lines with 32-bit ints: i + r + 1 must stay well below 2^31.
  for (const auto& scale : plan_.passes)
    for (const auto& pass : scale)
      if (std::uint64_t(pass.radius) + std::max(w, h) + 2 >= (std::uint64_t(1) << 30))
        throw Error(ErrorKind::invalid_argument, "MSRCR box radius " + std::to_string(pass.radius) + " is too large for the Vulkan backend");

  // Tables: the plan's values and the box constants per axis, scale and pass.
  GpuTables t{};
  const auto& pt = plan_.tables;
  std::copy(pt.inv_cell.begin(), pt.inv_cell.end(), t.values + table_inv_cell);
  std::copy(pt.ln_cell.begin(), pt.ln_cell.end(), t.values + table_ln_cell);
  std::copy(pt.ln_pixel.begin(), pt.ln_pixel.end(), t.values + table_ln_pixel);
  std::copy(pt.ln_alpha_pixel.begin(), pt.ln_alpha_pixel.end(), t.values + table_ln_alpha_pixel);
  std::copy(pt.ln_sum.begin(), pt.ln_sum.end(), t.values + table_ln_sum);
  for (std::uint32_t axis = 0; axis < 2; ++axis)
    for (std::uint32_t s = 0; s < S; ++s)
      for (std::uint32_t k = 0; k < P; ++k) {
        const auto& bp = plan_.passes[s][k];
        t.box[(axis * AQV_MSRCR_MAX_SCALES + s) * AQV_MSRCR_MAX_BOX_PASSES + k] = {bp.radius, bp.end_weight, bp.inv_weight, 0};
      }
  const std::uint64_t table_bytes = sizeof t;
  check_size("an input image", (input.bytes() + 3) / 4 * 4);
  check_size("an output image", (output_desc().bytes() + 3) / 4 * 4);
  check_size("blur planes", 4 * std::uint64_t(C) * S * plane_size_);

  tables_ = Buffer(device, table_bytes, work_usage | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryUse::device);
  constexpr VkBufferUsageFlags texel_usage = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
  intensity_ = Buffer(device, 4 * std::uint64_t(C) * plane_size_, work_usage | texel_usage, MemoryUse::device);
  planes_a_ = Buffer(device, 4 * std::uint64_t(C) * S * plane_size_, work_usage | texel_usage, MemoryUse::device);
  planes_b_ = Buffer(device, 4 * std::uint64_t(C) * S * plane_size_, work_usage | texel_usage, MemoryUse::device);
  retinex_ = Buffer(device, 4 * std::uint64_t(C) * plane_size_, work_usage | texel_usage, MemoryUse::device);
  histogram_ = Buffer(device, balance() ? 4 * C * AQV_MSRCR_HIST_BINS : 4, work_usage, MemoryUse::device);
  bounds_ = Buffer(device, 4 * 2 * C, work_usage | texel_usage, MemoryUse::device);

  // The kernels read their planes through texel views when they fit the device's
  // maxTexelBufferElements (else through the storage buffers; the views then cover a prefix only,
  // to keep the descriptors valid).
  const std::uint64_t max_texels = device.limits().maxTexelBufferElements;
  const bool texel_reads = std::uint64_t(C) * S * plane_size_ / 4 <= max_texels &&
                           std::uint64_t(C) * plane_size_ <= max_texels;
  auto texel_view = [&](const Buffer& b, VkFormat format, std::uint64_t texel_bytes) {
    return TexelView(device, b, format, std::min<std::uint64_t>(b.size(), texel_bytes * max_texels) / texel_bytes * texel_bytes);
  };
  intensity_texels_ = texel_view(intensity_, VK_FORMAT_R32G32B32A32_SFLOAT, 16);
  a_texels_ = texel_view(planes_a_, VK_FORMAT_R32G32B32A32_SFLOAT, 16);
  b_texels_ = texel_view(planes_b_, VK_FORMAT_R32G32B32A32_SFLOAT, 16);
  intensity_scalars_ = texel_view(intensity_, VK_FORMAT_R32_SFLOAT, 4);
  retinex_scalars_ = texel_view(retinex_, VK_FORMAT_R32_SFLOAT, 4);
  bounds_scalars_ = texel_view(bounds_, VK_FORMAT_R32_UINT, 4);

  Buffer staging(device, table_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::staging);
  std::memcpy(staging.mapped(), &t, sizeof t);
  // Upload the tables once, and zero the work planes: their padding is read (never used) by the
  // passes, and must hold finite values from the start.
  device.run_now([&](VkCommandBuffer cmd) {
    VkBufferCopy region{0, 0, table_bytes};
    vkCmdCopyBuffer(cmd, staging.handle(), tables_.handle(), 1, &region);
    for (const Buffer* b : {&intensity_, &planes_a_, &planes_b_, &retinex_})
      vkCmdFillBuffer(cmd, b->handle(), 0, VK_WHOLE_SIZE, 0u);
  });

  push_.width = w;
  push_.height = h;
  push_.pixels = std::uint32_t(pixels_);
  push_.rank_lo = plan_.rank_lo;
  push_.rank_hi = plan_.rank_hi;
  push_.out_bytes = std::uint32_t(output_desc().bytes());
  push_.plane_size = std::uint32_t(plane_size_);
  push_.padded_width = padded_w_;
  push_.padded_height = padded_h_;
  push_.inv_scales = plan_.inv_scales;
  push_.gain = plan_.params.gain;
  push_.offset = plan_.params.offset;

  // Pipelines (created on first use per device and constants, then reused by every plan).
  const std::uint32_t L = device.local_size();
  using Constants = std::array<std::uint32_t, AQV_MSRCR_SPEC_COUNT>;
  Constants k{};
  k[AQV_MSRCR_SPEC_LOCAL_SIZE] = L;
  k[AQV_MSRCR_SPEC_CHANNELS] = C;
  k[AQV_MSRCR_SPEC_SCALES] = S;
  k[AQV_MSRCR_SPEC_PASSES] = P;
  k[AQV_MSRCR_SPEC_IN_CHANNELS] = std::uint32_t(plan_.in_channels);
  k[AQV_MSRCR_SPEC_MODE] = balance() ? AQV_MSRCR_OUTPUT_BALANCE : AQV_MSRCR_OUTPUT_GAIN_OFFSET;
  k[AQV_MSRCR_SPEC_SOURCE] = 0;
  k[AQV_MSRCR_SPEC_TARGET] = 0;
  k[AQV_MSRCR_SPEC_LONG] = 0;
  // Divergent table lookups: uniform buffer on CPU devices (lavapipe gathers those cheaply), storage
  // buffer on GPUs (some constant caches serialise divergent uniform reads).
  k[AQV_MSRCR_SPEC_TABLES_UBO] = device.info().software ? 1u : 0u;
  k[AQV_MSRCR_SPEC_TEXEL_READS] = texel_reads ? 1u : 0u;
  load_ = device.pipeline("msrcr_load", k);
  combine_ = device.pipeline("msrcr_combine", k);
  output_ = device.pipeline("msrcr_output", k);
  if (balance()) {
    Constants b = k;
    b[AQV_MSRCR_SPEC_LOCAL_SIZE] = bounds_local_size(device.limits());
    bounds_kernel_ = device.pipeline("msrcr_bounds", b);
  }
  // The box passes have few invocations (4 lines each): on a CPU device (lavapipe) every lane of a
  // workgroup costs as much as an active one, so their workgroups are one subgroup there.
  std::uint32_t box_local = L;
  if (device.info().software) box_local = std::min(L, std::max(8u, device.details().subgroup_size));
  auto box_pipeline = [&](std::uint32_t source, std::uint32_t target, bool long_support, bool transpose) {
    Constants c = k;
    c[AQV_MSRCR_SPEC_LOCAL_SIZE] = box_local;
    c[AQV_MSRCR_SPEC_SOURCE] = source;
    c[AQV_MSRCR_SPEC_TARGET] = target;
    c[AQV_MSRCR_SPEC_LONG] = long_support ? 1u : 0u;
    c[AQV_MSRCR_SPEC_TRANSPOSE] = transpose ? 1u : 0u;
    return device.pipeline("msrcr_box", c);
  };
  // Whether pass k along a line of n samples has a support wrapping more than once for some scale.
  auto long_support = [&](std::uint32_t pass, std::uint32_t n) {
    for (std::uint32_t s = 0; s < S; ++s)
      if (std::int64_t(plan_.passes[s][pass].radius) > std::int64_t(n) - 2) return true;
    return false;
  };
  // Column passes on [y][x] planes, along y: intensity -> A -> B -> A ...; the last one stores its
  // result transposed, into [x][y] planes, where the row passes then run along x.
  std::uint32_t from = planes_intensity, to = planes_a;
  for (std::uint32_t pass = 0; pass < P; ++pass) {
    BoxStep step{box_pipeline(from, to, long_support(pass, h), pass + 1 == P), "box_columns", push_,
                 device.grid(padded_w_ / 4, box_local, C * S)};
    step.push.items = padded_w_ / 4;
    step.push.line_length = h;
    step.push.line_stride4 = padded_w_ / 4;
    step.push.pass_index = pass;
    step.push.axis = 0;
    box_steps_.push_back(step);
    from = to;
    to = other(to);
  }
  for (std::uint32_t pass = 0; pass < P; ++pass) {
    BoxStep step{box_pipeline(from, to, long_support(pass, w), false), "box_rows", push_, device.grid(padded_h_ / 4, box_local, C * S)};
    step.push.items = padded_h_ / 4;
    step.push.line_length = w;
    step.push.line_stride4 = padded_h_ / 4;
    step.push.pass_index = pass;
    step.push.axis = 1;
    box_steps_.push_back(step);
    from = to;
    to = other(to);
  }
  // Pass g of the 2P writes A when g is even, B when odd: the blurred planes always end in planes B,
  // where msrcr_combine (AQV_MSRCR_BINDING_PLANES_B) and enqueue_read_intermediates read them.
  if (from != planes_b) throw Error(ErrorKind::device, "internal: the blurred planes must end in planes B");

  out_words_ = std::uint32_t((output_desc().bytes() + 3) / 4);
  load_grid_ = device.grid(std::uint64_t(padded_h_) * (padded_w_ / 4), L);
  combine_grid_ = device.grid(std::uint64_t(w) * (padded_h_ / 4), L);
  output_grid_ = device.grid(out_words_, L);
  if (C > device.limits().maxComputeWorkGroupCount[0])
    throw Error(ErrorKind::invalid_argument, "the device cannot launch one workgroup per channel");
}

void VulkanMsrcr::record(Stream& stream, const DeviceImage& src, DeviceImage& dst) {
  VulkanStream& s = device_.stream_of(stream);
  const VulkanImage& in = device_.image_of(src, "MSRCR input image");
  const VulkanImage& out = device_.image_of(dst, "MSRCR output image");

  const VkDescriptorSet set = s.descriptor_set();
  // Every binding of msrcr_abi.h, by number: buffers, then the texel views.
  std::array<VkBuffer, AQV_MSRCR_BINDING_COUNT> buffers{};
  std::array<const VkBufferView*, AQV_MSRCR_BINDING_COUNT> views{};
  buffers[AQV_MSRCR_BINDING_INPUT] = in.buffer.handle();
  buffers[AQV_MSRCR_BINDING_OUTPUT] = out.buffer.handle();
  buffers[AQV_MSRCR_BINDING_TABLES] = tables_.handle();
  buffers[AQV_MSRCR_BINDING_INTENSITY] = intensity_.handle();
  buffers[AQV_MSRCR_BINDING_PLANES_A] = planes_a_.handle();
  buffers[AQV_MSRCR_BINDING_PLANES_B] = planes_b_.handle();
  buffers[AQV_MSRCR_BINDING_RETINEX] = retinex_.handle();
  buffers[AQV_MSRCR_BINDING_HISTOGRAM] = histogram_.handle();
  buffers[AQV_MSRCR_BINDING_BOUNDS] = bounds_.handle();
  buffers[AQV_MSRCR_BINDING_TABLES_UNIFORM] = tables_.handle();
  views[AQV_MSRCR_BINDING_INTENSITY_TEXELS] = intensity_texels_.handle();
  views[AQV_MSRCR_BINDING_A_TEXELS] = a_texels_.handle();
  views[AQV_MSRCR_BINDING_B_TEXELS] = b_texels_.handle();
  views[AQV_MSRCR_BINDING_INTENSITY_SCALARS] = intensity_scalars_.handle();
  views[AQV_MSRCR_BINDING_RETINEX_SCALARS] = retinex_scalars_.handle();
  views[AQV_MSRCR_BINDING_BOUNDS_SCALARS] = bounds_scalars_.handle();
  std::array<VkDescriptorBufferInfo, AQV_MSRCR_BINDING_COUNT> infos{};
  std::array<VkWriteDescriptorSet, AQV_MSRCR_BINDING_COUNT> writes{};
  for (std::uint32_t i = 0; i < AQV_MSRCR_BINDING_COUNT; ++i) {
    infos[i] = {buffers[i], 0, VK_WHOLE_SIZE};
    writes[i].sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    writes[i].dstSet = set;
    writes[i].dstBinding = i;
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = descriptor_type(i);
    if (writes[i].descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER)
      writes[i].pTexelBufferView = views[i];
    else
      writes[i].pBufferInfo = &infos[i];
  }
  vkUpdateDescriptorSets(device_.handle(), AQV_MSRCR_BINDING_COUNT, writes.data(), 0, nullptr);

  MsrcrPush p = push_;
  if (balance()) s.fill(histogram_.handle(), VK_WHOLE_SIZE, 0u);
  p.items = padded_h_ * (padded_w_ / 4);
  s.dispatch("msrcr_load", load_, set, p, load_grid_);
  for (const BoxStep& step : box_steps_) s.dispatch(step.name, step.pipeline, set, step.push, step.grid);
  p.items = plan_.width * (padded_h_ / 4);
  s.dispatch("msrcr_combine", combine_, set, p, combine_grid_);
  if (balance()) {
    p.items = 0;
    s.dispatch("msrcr_bounds", bounds_kernel_, set, p, Grid{std::uint32_t(plan_.out_channels), 1, 1});
  }
  p.items = out_words_;
  s.dispatch("msrcr_output", output_, set, p, output_grid_);
  enqueued_ = true;
}

void VulkanMsrcr::enqueue_read_intermediates(Stream& stream, std::vector<float>& blurred, std::vector<float>& retinex,
                                             std::vector<std::uint32_t>& bounds) {
  VulkanStream& s = device_.stream_of(stream);
  if (!enqueued_) {
    blurred.clear();
    retinex.clear();
    bounds.clear();
    return;
  }
  const std::size_t C = std::size_t(plan_.out_channels), S = std::size_t(plan_.scales()), n = std::size_t(pixels_);
  blurred.resize(C * S * n);
  retinex.resize(C * n);
  bounds.resize(balance() ? 2 * C : 0);
  // The work planes are [x][y] and padded: the host puts them back into the reference's [y][x] layout.
  auto read_planes = [&](const Buffer& from, float* to, std::size_t planes) {
    const std::size_t bytes = planes * plane_size_ * sizeof(float);
    const VulkanStream::StagingSlice slice = s.stage(bytes);
    s.copy("download", from.handle(), 0, slice.buffer, slice.offset, bytes);
    s.on_complete(
        [to, data = slice.data, planes, w = std::size_t(plan_.width), h = std::size_t(plan_.height),
         ph = std::size_t(padded_h_), ps = std::size_t(plane_size_)] {
          const float* src = reinterpret_cast<const float*>(data);
          for (std::size_t p = 0; p < planes; ++p)
            for (std::size_t y = 0; y < h; ++y)
              for (std::size_t x = 0; x < w; ++x) to[(p * h + y) * w + x] = src[p * ps + x * ph + y];
        },
        true);
  };
  read_planes(planes_b_, blurred.data(), C * S);
  read_planes(retinex_, retinex.data(), C);
  if (!bounds.empty()) {
    const std::size_t bytes = bounds.size() * sizeof(std::uint32_t);
    const VulkanStream::StagingSlice slice = s.stage(bytes);
    s.copy("download", bounds_.handle(), 0, slice.buffer, slice.offset, bytes);
    s.on_complete([to = bounds.data(), data = slice.data, bytes] { std::memcpy(to, data, bytes); }, true);
  }
}

}  // namespace

std::unique_ptr<Msrcr> make(VulkanDevice& device, const Msrcr::Spec& spec) {
  return std::make_unique<VulkanMsrcr>(device, spec);
}

}  // namespace aquavis::vk
