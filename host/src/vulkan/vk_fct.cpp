// One frame of the Fast Compressive Tracker on the Vulkan backend (FctScorer), equal to
// reference::fct::run_frame word for word and bit for bit. Buffers, all device-local:
//  - static:   the feature bank (m x AQV_FCT_FEATURE_WORDS int32), then the coarse and the fine offsets
//              (dx, dy pairs), uploaded once at creation;
//  - integral: the frame's (w+1) x (h+1) uint32 integral image, rewritten by every enqueue;
//  - inputs:   the frame's classifier terms (m x AQV_FCT_TERM_WORDS floats), then the positive and the
//              frame's negative offsets, uploaded per enqueue through the stream's staging arena;
//  - results:  a header (coarse best x, y, best x, y, coarse score, score), the coarse and the fine
//              scores per offset, the valid flags of the training samples (positives, then negatives)
//              and their features ([sample][feature]).
// One enqueue records in the stream's command buffer (so in one submission, with the stream's barrier
// before every command): the upload of the inputs, kernels/vulkan/fct_integral.comp (row sums, then
// column sums), and when searching the four search steps of kernels/vulkan/fct_samples.comp (coarse
// scores, coarse argmax, fine scores around the coarse best that the argmax left in the results header,
// fine argmax), then the training features at the best position, and the download of the results into
// the staging arena, copied to host memory when the submission completes. collect() builds the
// FrameResult from that copy. The offsets (start position, list offsets, counts) and the terms' summed
// offset travel as push constants.
#include <algorithm>
#include <array>
#include <bit>
#include <cstring>
#include <string>
#include <utility>

#include "aquavis/ops/fct_scorer.hpp"
#include "fct_constants.h"
#include "fct_abi.h"
#include "vk_device.hpp"

namespace aquavis::vk {
namespace {

namespace fct = reference::fct;

// The kernels' bindings, constants, push block and results header: kernels/common/fct_abi.h.
AQV_VK_PUSH_STRUCT(FctPush, AQV_FCT_PUSH)
static_assert(storage_bindings({AQV_FCT_BINDING_FRAME, AQV_FCT_BINDING_STATIC, AQV_FCT_BINDING_INTEGRAL, AQV_FCT_BINDING_INPUTS,
                                AQV_FCT_BINDING_RESULTS}));

// The STEP constants of fct_integral.comp and fct_samples.comp.
enum class IntegralStep : std::uint32_t { rows = AQV_FCT_INTEGRAL_ROWS, columns = AQV_FCT_INTEGRAL_COLUMNS };
enum class SampleStep : std::uint32_t {
  score_coarse = AQV_FCT_SAMPLES_SCORE_COARSE,
  score_fine = AQV_FCT_SAMPLES_SCORE_FINE,
  best_coarse = AQV_FCT_SAMPLES_BEST_COARSE,
  best_fine = AQV_FCT_SAMPLES_BEST_FINE,
  features = AQV_FCT_SAMPLES_FEATURES
};

constexpr std::uint32_t header_words = AQV_FCT_HEADER_WORDS;

// Negative offsets the buffers hold at first (FctParams::max_negatives is 100 by default); more grow them.
constexpr std::uint32_t initial_negatives = 128;

constexpr VkBufferUsageFlags input_usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr VkBufferUsageFlags plane_usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkBufferUsageFlags results_usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT;

class VulkanFctScorer final : public FctScorer {
 public:
  VulkanFctScorer(VulkanDevice& device, const Spec& spec);
  ~VulkanFctScorer() override { device_.wait_idle(); }  // submitted work may still use the buffers
  VulkanFctScorer(const VulkanFctScorer&) = delete;
  VulkanFctScorer& operator=(const VulkanFctScorer&) = delete;

  fct::FrameResult collect() override;

 protected:
  void record(Stream& stream, const DeviceImage& frame, const fct::ScoreTerms& terms, const fct::FrameInput& input) override;

 private:
  // The results of one enqueue, written by the completion of its submission; shared with that
  // completion, which may run after this op is gone.
  struct Download {
    std::vector<std::uint32_t> words;  // the results buffer's first words
    std::uint64_t enqueue = 0;         // which enqueue (1, 2, ...) they belong to; 0: none yet
    bool search = false;
    fct::Position start;
    std::size_t negatives = 0;
  };

  // Word offsets in the inputs and results buffers for `negatives` negative offsets.
  std::uint32_t inputs_words(std::uint32_t negatives) const { return positives_offset_ + 2 * (positives_ + negatives); }
  std::uint32_t valid_offset() const { return header_words + coarse_ + fine_; }
  std::uint32_t values_offset(std::uint32_t negatives) const { return valid_offset() + positives_ + negatives; }
  std::uint32_t results_words(std::uint32_t negatives) const {
    return values_offset(negatives) + (positives_ + negatives) * features_;
  }
  void allocate_frame_buffers(std::uint32_t negatives);
  VkDescriptorSet bind(VulkanStream& s, VkBuffer frame) const;

  VulkanDevice& device_;
  std::uint32_t features_ = 0, coarse_ = 0, fine_ = 0, positives_ = 0;
  std::uint32_t coarse_offset_ = 0, fine_offset_ = 0;  // static words
  std::uint32_t positives_offset_ = 0;                 // inputs words (the terms come first)
  std::uint32_t negative_capacity_ = 0;
  Buffer static_, integral_, inputs_, results_;
  std::vector<Buffer> retired_;  // outgrown buffers that recorded work may still name; freed with the op
  VkPipeline rows_ = VK_NULL_HANDLE, columns_ = VK_NULL_HANDLE;
  VkPipeline score_coarse_ = VK_NULL_HANDLE, score_fine_ = VK_NULL_HANDLE;
  VkPipeline best_coarse_ = VK_NULL_HANDLE, best_fine_ = VK_NULL_HANDLE, features_pipeline_ = VK_NULL_HANDLE;
  Grid rows_grid_, columns_grid_, coarse_grid_, fine_grid_, one_grid_;
  std::shared_ptr<Download> download_ = std::make_shared<Download>();
  std::uint64_t enqueues_ = 0;
};

VulkanFctScorer::VulkanFctScorer(VulkanDevice& device, const Spec& spec) : FctScorer(spec), device_(device) {
  const fct::FrameSetup& setup = spec.setup;
  const int channels = spec.channels;
  const fct::FeatureBank& bank = setup.bank;
  const ImageDesc& desc = frame_desc();
  // The kernels index the frame's bytes and the integral image with 32-bit uints; descriptors cover
  // whole buffers.
  const std::uint64_t integral_words = (std::uint64_t(setup.frame_width) + 1) * (std::uint64_t(setup.frame_height) + 1);
  const std::uint64_t limit = device.limits().maxStorageBufferRange;
  if (integral_words >= (std::uint64_t(1) << 32) || std::uint64_t(desc.bytes()) >= (std::uint64_t(1) << 32) ||
      4 * integral_words > limit)
    throw Error(ErrorKind::invalid_argument, "FCT: the integral image of a " + to_string(desc) + " frame needs " +
                                                 std::to_string(4 * integral_words) +
                                                 " bytes, more than this device's maxStorageBufferRange (" + std::to_string(limit) + ")");

  features_ = std::uint32_t(bank.count);
  coarse_ = std::uint32_t(setup.coarse.size());
  fine_ = std::uint32_t(setup.fine.size());
  positives_ = std::uint32_t(setup.positives.size());

  // The static words: the bank, the coarse and the fine offsets.
  coarse_offset_ = std::uint32_t(bank.words.size());
  fine_offset_ = coarse_offset_ + 2 * coarse_;
  std::vector<std::int32_t> words(bank.words);
  for (const std::vector<fct::Offset>* list : {&setup.coarse, &setup.fine})
    for (const fct::Offset& o : *list) words.insert(words.end(), {o.dx, o.dy});
  const VkDeviceSize static_bytes = 4 * VkDeviceSize(words.size());
  static_ = Buffer(device, static_bytes, input_usage, MemoryUse::device);
  {
    Buffer staging(device, static_bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryUse::staging);
    std::memcpy(staging.mapped(), words.data(), std::size_t(static_bytes));
    device.run_now([&](VkCommandBuffer cmd) {
      const VkBufferCopy region{0, 0, static_bytes};
      vkCmdCopyBuffer(cmd, staging.handle(), static_.handle(), 1, &region);
    });
  }
  integral_ = Buffer(device, 4 * integral_words, plane_usage, MemoryUse::device);
  positives_offset_ = features_ * AQV_FCT_TERM_WORDS;
  allocate_frame_buffers(initial_negatives);

  const std::uint32_t local = device.local_size();
  using Constants = std::array<std::uint32_t, AQV_FCT_SPEC_COUNT>;
  Constants k{};
  k[AQV_FCT_SPEC_LOCAL_SIZE] = local;
  k[AQV_FCT_SPEC_CHANNELS] = std::uint32_t(channels);
  auto integral = [&](IntegralStep step) {
    Constants c = k;
    c[AQV_FCT_SPEC_STEP] = std::uint32_t(step);
    return device.pipeline("fct_integral", c);
  };
  rows_ = integral(IntegralStep::rows);
  columns_ = integral(IntegralStep::columns);
  auto samples = [&](SampleStep step) {
    Constants c{};
    c[AQV_FCT_SPEC_LOCAL_SIZE] = step == SampleStep::best_coarse || step == SampleStep::best_fine ? 1u : local;
    c[AQV_FCT_SPEC_STEP] = std::uint32_t(step);
    return device.pipeline("fct_samples", c);
  };
  score_coarse_ = samples(SampleStep::score_coarse);
  score_fine_ = samples(SampleStep::score_fine);
  best_coarse_ = samples(SampleStep::best_coarse);
  best_fine_ = samples(SampleStep::best_fine);
  features_pipeline_ = samples(SampleStep::features);
  rows_grid_ = device.grid(std::uint64_t(setup.frame_height) + 1, local);
  columns_grid_ = device.grid(std::uint64_t(setup.frame_width) + 1, local);
  coarse_grid_ = device.grid(coarse_, local);
  fine_grid_ = device.grid(fine_, local);
  one_grid_ = device.grid(1, 1);
}

void VulkanFctScorer::allocate_frame_buffers(std::uint32_t negatives) {
  const std::uint64_t limit = device_.limits().maxStorageBufferRange;
  const std::uint64_t results = 4 * std::uint64_t(results_words(negatives));
  if (results > limit || std::uint64_t(results_words(negatives)) >= (std::uint64_t(1) << 32) / 4)
    throw Error(ErrorKind::invalid_argument, "FCT: the training features of " + std::to_string(negatives) + " negatives need " +
                                                 std::to_string(results) + " bytes, more than this device's maxStorageBufferRange (" +
                                                 std::to_string(limit) + ")");
  if (inputs_) retired_.push_back(std::move(inputs_));
  if (results_) retired_.push_back(std::move(results_));
  inputs_ = Buffer(device_, 4 * VkDeviceSize(inputs_words(negatives)), input_usage, MemoryUse::device);
  results_ = Buffer(device_, results, results_usage, MemoryUse::device);
  negative_capacity_ = negatives;
}

VkDescriptorSet VulkanFctScorer::bind(VulkanStream& s, VkBuffer frame) const {
  const VkDescriptorSet set = s.descriptor_set();
  const std::array<std::pair<std::uint32_t, VkBuffer>, 5> buffers{{{AQV_FCT_BINDING_FRAME, frame},
                                                                   {AQV_FCT_BINDING_STATIC, static_.handle()},
                                                                   {AQV_FCT_BINDING_INTEGRAL, integral_.handle()},
                                                                   {AQV_FCT_BINDING_INPUTS, inputs_.handle()},
                                                                   {AQV_FCT_BINDING_RESULTS, results_.handle()}}};
  bind_whole_buffers(device_.handle(), set, buffers);
  return set;
}

void VulkanFctScorer::record(Stream& stream, const DeviceImage& frame, const fct::ScoreTerms& terms, const fct::FrameInput& input) {
  VulkanStream& s = device_.stream_of(stream);
  const fct::FrameSetup& plan = setup();
  const fct::FeatureBank& bank = plan.bank;
  const VkBuffer frame_buffer = device_.image_of(frame, "FCT frame").buffer.handle();
  if (input.negatives.size() > negative_capacity_) {
    if (input.negatives.size() > std::size_t(0x10000000))
      throw Error(ErrorKind::invalid_argument, "FCT: " + std::to_string(input.negatives.size()) + " negatives are too many");
    allocate_frame_buffers(std::bit_ceil(std::uint32_t(input.negatives.size())));
  }
  const std::uint32_t negatives = std::uint32_t(input.negatives.size());

  // The frame's inputs: terms (zeros when not searching), positive and negative offsets.
  const std::uint32_t in_words = inputs_words(negatives);
  const VulkanStream::StagingSlice in = s.stage(4 * VkDeviceSize(in_words));
  {
    auto* w = reinterpret_cast<std::uint32_t*>(in.data);
    if (input.search) std::memcpy(w, terms.words.data(), 4 * std::size_t(positives_offset_));
    else std::memset(w, 0, 4 * std::size_t(positives_offset_));
    std::uint32_t at = positives_offset_;
    const std::array<const std::vector<fct::Offset>*, 2> lists{&plan.positives, &input.negatives};
    for (const std::vector<fct::Offset>* list : lists)
      for (const fct::Offset& o : *list) {
        w[at++] = std::uint32_t(o.dx);
        w[at++] = std::uint32_t(o.dy);
      }
  }
  s.copy("fct_upload", in.buffer, in.offset, inputs_.handle(), 0, 4 * VkDeviceSize(in_words));

  const VkDescriptorSet set = bind(s, frame_buffer);
  FctPush push;
  push.width = std::uint32_t(plan.frame_width);
  push.height = std::uint32_t(plan.frame_height);
  push.box_w = bank.box_w;
  push.box_h = bank.box_h;
  push.start_x = input.start.x;
  push.start_y = input.start.y;
  push.features = features_;
  push.score_offset = input.search ? terms.offset : 0.0f;
  auto run = [&](const char* name, VkPipeline pipeline, FctPush p, Grid grid) {
    s.dispatch(name, pipeline, set, p, grid);
  };

  FctPush p = push;
  p.items = push.height + 1;
  run("fct_integral_rows", rows_, p, rows_grid_);
  p.items = push.width + 1;
  run("fct_integral_cols", columns_, p, columns_grid_);

  if (input.search) {
    p = push;
    p.count = p.items = coarse_;
    p.list_offset = coarse_offset_;
    p.scores_offset = header_words;
    run("fct_score_coarse", score_coarse_, p, coarse_grid_);
    p.items = 1;
    run("fct_best_coarse", best_coarse_, p, one_grid_);
    p = push;
    p.count = p.items = fine_;
    p.list_offset = fine_offset_;
    p.scores_offset = header_words + coarse_;
    run("fct_score_fine", score_fine_, p, fine_grid_);
    p.items = 1;
    run("fct_best_fine", best_fine_, p, one_grid_);
  }

  const std::uint64_t samples = std::uint64_t(positives_) + negatives;
  if (samples > 0) {
    p = push;
    p.count = std::uint32_t(samples);
    p.items = std::uint32_t(samples * features_);
    p.list_offset = positives_offset_;
    p.base_from_best = input.search ? 1u : 0u;
    p.valid_offset = valid_offset();
    p.values_offset = values_offset(negatives);
    run("fct_training_features", features_pipeline_, p, device_.grid(samples * features_, device_.local_size()));
  }

  const VkDeviceSize bytes = 4 * VkDeviceSize(results_words(negatives));
  const VulkanStream::StagingSlice out = s.stage(bytes);
  s.copy("fct_download", results_.handle(), 0, out.buffer, out.offset, bytes);
  ++enqueues_;
  s.on_complete(
      [download = download_, data = out.data, bytes, enqueue = enqueues_, search = input.search, start = input.start,
       count = input.negatives.size()] {
        download->words.resize(std::size_t(bytes / 4));
        std::memcpy(download->words.data(), data, std::size_t(bytes));
        download->enqueue = enqueue;
        download->search = search;
        download->start = start;
        download->negatives = count;
      },
      true);
}

fct::FrameResult VulkanFctScorer::collect() {
  if (enqueues_ == 0) throw Error(ErrorKind::invalid_argument, "FCT: collect() before any enqueue()");
  const Download& d = *download_;
  if (d.enqueue != enqueues_)
    throw Error(ErrorKind::invalid_argument, "FCT: collect() before the stream of the last enqueue() was waited for");
  const std::uint32_t* w = d.words.data();
  const std::uint32_t negatives = std::uint32_t(d.negatives);
  auto floats = [&](std::uint32_t offset, std::uint32_t count) {
    std::vector<float> v(static_cast<std::size_t>(count));
    std::memcpy(v.data(), w + offset, 4 * std::size_t(count));
    return v;
  };
  fct::FrameResult r;
  r.coarse_best = r.best = d.start;
  if (d.search) {
    r.coarse_best = {std::int32_t(w[AQV_FCT_HEADER_COARSE_X]), std::int32_t(w[AQV_FCT_HEADER_COARSE_Y])};
    r.best = {std::int32_t(w[AQV_FCT_HEADER_BEST_X]), std::int32_t(w[AQV_FCT_HEADER_BEST_Y])};
    r.coarse_score = std::bit_cast<float>(w[AQV_FCT_HEADER_COARSE_SCORE]);
    r.score = std::bit_cast<float>(w[AQV_FCT_HEADER_SCORE]);
    r.coarse_scores = floats(header_words, coarse_);
    r.fine_scores = floats(header_words + coarse_, fine_);
  }
  const std::size_t m = features_;
  const std::uint32_t* valid = w + valid_offset();
  const std::uint32_t* values = w + values_offset(negatives);
  for (std::uint32_t o = 0; o < positives_; ++o) r.positive_valid.push_back(static_cast<std::uint8_t>(valid[o]));
  for (std::uint32_t o = 0; o < negatives; ++o) r.negative_valid.push_back(static_cast<std::uint8_t>(valid[positives_ + o]));
  r.positive_features.resize(std::size_t(positives_) * m);
  r.negative_features.resize(std::size_t(negatives) * m);
  std::memcpy(r.positive_features.data(), values, 4 * r.positive_features.size());
  std::memcpy(r.negative_features.data(), values + r.positive_features.size(), 4 * r.negative_features.size());
  return r;
}

}  // namespace

std::unique_ptr<FctScorer> make(VulkanDevice& device, const FctScorer::Spec& spec) {
  return std::make_unique<VulkanFctScorer>(device, spec);
}

}  // namespace aquavis::vk
