// The Fast Compressive Tracker's frame work on OpenCL: kernels/opencl/fct.cl, specialised per channel count
// and lane width. reference::fct::run_frame, bit for bit. Each enqueue records, in order, with no host
// wait in between:
//   fct_write_terms      the classifier terms (m x 4 floats; searches only) from staging the stream keeps
//   fct_write_negatives  the frame's negative offsets, likewise (when there are any)
//   fct_integral_rows    the row sums of the grey frame into rows 1..h of the (w+1) x (h+1) uint image
//   fct_integral_cols    the column sums (row 0 and column 0 are 0): the integral image
//   fct_score_coarse     searches: every coarse candidate's features and naive-Bayes score
//   fct_argmax_coarse    the first maximum in offset order among the candidates that fit
//   fct_score_fine       the fine candidates around that position, read from the device
//   fct_argmax_fine      their first maximum: the frame's best position
//   fct_features         the training features (positives, then negatives) at the best position (the
//                        start when there is no search) and their valid flags
//   fct_read             one non-blocking download of everything into host memory of this object
// The feature bank and the fixed offset lists (coarse, fine, positives) are uploaded once at creation.
// Shapes: on CPU devices such as PoCL (tuning vec > 1), which run a work-group as a loop on one core,
// a work-item scans a row, AQV_VEC columns, scores a candidate or computes all features of a sample; on
// GPUs (vec = 1, e.g. AQUAVIS_OPENCL_TUNING=vec=1,...) a work-group scans a row and scores a candidate
// (its work-items take the features, work-item 0 adds their terms up in feature order), and a work-item
// computes one feature of one sample.
#include <algorithm>
#include <climits>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "aquavis/ops/fct_scorer.hpp"
#include "aquavis/reference/fct.hpp"
#include "cl_device.hpp"
#include "fct_constants.h"

namespace aquavis::opencl {
namespace {

namespace fct = reference::fct;

// The results buffer (int words): the coarse and the final best as records (x, y, score bits), then the
// coarse scores, the fine scores, the training samples' valid flags (positives, then up to the negative
// capacity) and their features (sample-major, m per sample).
constexpr std::size_t kCoarseRecord = 0;
constexpr std::size_t kFineRecord = 3;
constexpr std::size_t kHeaderWords = 8;
constexpr std::size_t kChunk = 256;  // AQV_FCT_CHUNK: the largest work-group of the work-group kernels

struct Layout {
  std::size_t coarse = 0, fine = 0, valid = 0, features = 0, total = 0;
};

class ClFctScorer final : public FctScorer {
 public:
  ClFctScorer(ClDevice& device, const Spec& spec);
  fct::FrameResult collect() override;

 protected:
  void record(Stream& stream, const DeviceImage& frame, const fct::ScoreTerms& terms, const fct::FrameInput& input) override;

 private:
  MemHandle buffer(std::size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE) const;
  Layout layout() const;
  void allocate_negatives(std::size_t capacity);
  void search(ClStream& s, const std::vector<fct::Offset>& offsets, std::size_t first, fct::Position base, int base_word,
              std::size_t scores_word, std::size_t out_word, float offset, const char* score_step, const char* argmax_step);

  ClDevice& device_;
  cl_uint features_ = 0, stride_ = 0;
  std::size_t fine_first_ = 0, positives_first_ = 0;  // in the offsets buffer, after the coarse offsets

  bool gpu_shapes_ = false;
  KernelHandle k_rows_, k_cols_, k_score_, k_argmax_, k_features_;
  std::size_t rows_local_ = 1, cols_local_ = 1, cols_lanes_ = 1, score_local_ = 1, argmax_local_ = 1;
  std::size_t features_local_[2] = {1, 1};
  cl_uint per_item_ = 1;  // features per work-item of fct_features

  MemHandle ii_, bank_, offsets_, terms_, negatives_, results_;
  std::size_t negative_capacity_ = 0;
  std::shared_ptr<std::vector<cl_int>> host_;  // the download of results_, kept alive by the stream
  std::shared_ptr<std::vector<float>> terms_staging_;
  std::shared_ptr<std::vector<cl_int>> negatives_staging_;

  bool enqueued_ = false, last_search_ = false;
  fct::Position last_start_;
  std::size_t last_negatives_ = 0;
};

ClFctScorer::ClFctScorer(ClDevice& device, const Spec& spec) : FctScorer(spec), device_(device) {
  const int channels = spec.channels;
  const fct::FeatureBank& bank = setup().bank;
  const int w = setup().frame_width, h = setup().frame_height;
  const std::size_t ii_words = (std::size_t(w) + 1) * (std::size_t(h) + 1);
  if (ii_words >= std::size_t(UINT_MAX) || ii_words * sizeof(cl_uint) > device.max_allocation())
    throw Error(ErrorKind::invalid_argument, "FCT on OpenCL: the integral image of a " + to_string(frame_desc()) + " frame (" +
                                                 std::to_string(ii_words * sizeof(cl_uint)) +
                                                 " bytes) is larger than the device '" + device.info().name + "' allows");
  features_ = static_cast<cl_uint>(bank.count);
  stride_ = static_cast<cl_uint>(w + 1);

  const Tuning& t = device.tuning();
  gpu_shapes_ = t.vec == 1;
  cols_lanes_ = std::size_t(t.vec);
  const std::string options = "-DAQV_FCT_CHANNELS=" + std::to_string(channels) + " -DAQV_VEC=" + std::to_string(t.vec);
  cl_program program = device.program("fct", options);
  k_rows_ = device.create_kernel(program, gpu_shapes_ ? "fct_integral_rows_wg" : "fct_integral_rows");
  k_cols_ = device.create_kernel(program, "fct_integral_cols");
  k_score_ = device.create_kernel(program, gpu_shapes_ ? "fct_score_wg" : "fct_score");
  k_argmax_ = device.create_kernel(program, "fct_argmax");
  k_features_ = device.create_kernel(program, "fct_features");
  auto fit = [&](std::size_t want, const KernelHandle& kernel) {
    return std::max<std::size_t>(1, std::min(want, device.max_work_group(kernel.get())));
  };
  cols_local_ = fit(t.box_local, k_cols_);
  if (gpu_shapes_) {
    // Work-group kernels: local arrays of kChunk entries.
    rows_local_ = fit(std::min<std::size_t>(std::max<std::size_t>(t.box_local, 32), kChunk), k_rows_);
    score_local_ = fit(std::min<std::size_t>(t.box_local, kChunk), k_score_);
    argmax_local_ = fit(std::min<std::size_t>(t.box_local, kChunk), k_argmax_);
    per_item_ = 1;
    features_local_[0] = fit(std::min<std::size_t>(t.box_local, round_up(features_, 32)), k_features_);
    features_local_[1] = 1;
  } else {
    // A work-group is a loop on one core: a few rows, candidates or samples per group, so that the groups
    // spread over the cores; argmax is one work-item's scan.
    rows_local_ = fit(4, k_rows_);
    score_local_ = fit(4, k_score_);
    argmax_local_ = 1;
    per_item_ = features_;
    features_local_[0] = 1;
    features_local_[1] = fit(4, k_features_);
  }

  ii_ = buffer(ii_words * sizeof(cl_uint));
  {
    cl_int err = CL_SUCCESS;
    bank_ = MemHandle(create_buffer(device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                     bank.words.size() * sizeof(cl_int), const_cast<std::int32_t*>(bank.words.data()), &err));
    AQV_CL_CHECK_CODE("clCreateBuffer(fct bank)", err);
    std::vector<cl_int> offsets;
    for (const auto* list : {&setup().coarse, &setup().fine, &setup().positives})
      for (const fct::Offset& o : *list) offsets.insert(offsets.end(), {o.dx, o.dy});
    fine_first_ = setup().coarse.size();
    positives_first_ = fine_first_ + setup().fine.size();
    offsets_ = MemHandle(create_buffer(device.context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                        offsets.size() * sizeof(cl_int), offsets.data(), &err));
    AQV_CL_CHECK_CODE("clCreateBuffer(fct offsets)", err);
  }
  terms_ = buffer(std::size_t(features_) * AQV_FCT_TERM_WORDS * sizeof(float), CL_MEM_READ_ONLY);
  allocate_negatives(128);
}

MemHandle ClFctScorer::buffer(std::size_t bytes, cl_mem_flags flags) const {
  cl_int err = CL_SUCCESS;
  MemHandle mem(create_buffer(device_.context(), flags, bytes, nullptr, &err));
  AQV_CL_CHECK_CODE("clCreateBuffer", err);
  return mem;
}

Layout ClFctScorer::layout() const {
  Layout l;
  l.coarse = kHeaderWords;
  l.fine = l.coarse + setup().coarse.size();
  l.valid = l.fine + setup().fine.size();
  l.features = l.valid + setup().positives.size() + negative_capacity_;
  l.total = l.features + (setup().positives.size() + negative_capacity_) * features_;
  return l;
}

// The negative offsets and the results grow together; a command still in flight keeps its buffers (OpenCL
// releases a memory object after the commands that use it) and its host memory (kept by its stream).
void ClFctScorer::allocate_negatives(std::size_t capacity) {
  negative_capacity_ = capacity;
  negatives_ = buffer(capacity * 2 * sizeof(cl_int), CL_MEM_READ_ONLY);
  const Layout l = layout();
  if (l.total > std::size_t(UINT_MAX) || l.total * sizeof(cl_int) > device_.max_allocation())
    throw Error(ErrorKind::invalid_argument, "FCT on OpenCL: " + std::to_string(capacity) +
                                                 " negatives need more result memory than the device '" +
                                                 device_.info().name + "' allows");
  results_ = buffer(l.total * sizeof(cl_int));
  host_ = std::make_shared<std::vector<cl_int>>(l.total, 0);
}

void ClFctScorer::search(ClStream& s, const std::vector<fct::Offset>& offsets, std::size_t first, fct::Position base,
                         int base_word, std::size_t scores_word, std::size_t out_word, float offset, const char* score_step,
                         const char* argmax_step) {
  const cl_mem ii = ii_.get(), bank = bank_.get(), terms = terms_.get(), offs = offsets_.get(), results = results_.get();
  const cl_int box_w = setup().bank.box_w, box_h = setup().bank.box_h, frame_w = setup().frame_width,
               frame_h = setup().frame_height;
  const cl_uint first_u = static_cast<cl_uint>(first), count = static_cast<cl_uint>(offsets.size()),
                scores_u = static_cast<cl_uint>(scores_word), out_u = static_cast<cl_uint>(out_word);
  const cl_int bx = base.x, by = base.y, bw = base_word;
  set_args(k_score_.get(), score_step, ii, stride_, bank, features_, terms, offset, box_w, box_h, frame_w, frame_h, offs, first_u,
           count, bx, by, bw, results, scores_u);
  const std::size_t global = gpu_shapes_ ? offsets.size() * score_local_ : round_up(offsets.size(), score_local_);
  s.dispatch(score_step, k_score_.get(), 1, &global, &score_local_);
  set_args(k_argmax_.get(), argmax_step, results, scores_u, offs, first_u, count, bx, by, bw, box_w, box_h, frame_w, frame_h, out_u);
  s.dispatch(argmax_step, k_argmax_.get(), 1, &argmax_local_, &argmax_local_);
}

void ClFctScorer::record(Stream& stream, const DeviceImage& frame, const fct::ScoreTerms& terms, const fct::FrameInput& input) {
  const fct::FeatureBank& bank = setup().bank;
  const std::size_t term_words = std::size_t(features_) * AQV_FCT_TERM_WORDS;
  ClStream& s = device_.stream_of(stream);
  const cl_mem frame_mem = device_.image_of(frame, "FCT frame").mem();
  const std::size_t n_neg = input.negatives.size();
  if (n_neg > negative_capacity_) allocate_negatives(std::max(n_neg, 2 * negative_capacity_));
  const Layout l = layout();

  if (input.search) {
    if (!terms_staging_ || terms_staging_.use_count() > 1) terms_staging_ = std::make_shared<std::vector<float>>(term_words);
    std::copy(terms.words.begin(), terms.words.end(), terms_staging_->begin());
    cl_event event = nullptr;
    AQV_CL_CHECK(clEnqueueWriteBuffer(s.queue(), terms_.get(), CL_FALSE, 0, term_words * sizeof(float), terms_staging_->data(),
                                      0, nullptr, &event));
    s.record("fct_write_terms", event);
    s.keep_alive(terms_staging_);
  }
  if (n_neg > 0) {
    if (!negatives_staging_ || negatives_staging_.use_count() > 1 || negatives_staging_->size() < 2 * n_neg)
      negatives_staging_ = std::make_shared<std::vector<cl_int>>(2 * negative_capacity_);
    for (std::size_t i = 0; i < n_neg; ++i) {
      (*negatives_staging_)[2 * i] = input.negatives[i].dx;
      (*negatives_staging_)[2 * i + 1] = input.negatives[i].dy;
    }
    cl_event event = nullptr;
    AQV_CL_CHECK(clEnqueueWriteBuffer(s.queue(), negatives_.get(), CL_FALSE, 0, 2 * n_neg * sizeof(cl_int),
                                      negatives_staging_->data(), 0, nullptr, &event));
    s.record("fct_write_negatives", event);
    s.keep_alive(negatives_staging_);
  }

  // The integral image.
  const cl_mem ii = ii_.get(), results = results_.get();
  const cl_uint w = static_cast<cl_uint>(setup().frame_width), h = static_cast<cl_uint>(setup().frame_height);
  set_args(k_rows_.get(), "fct_integral_rows", frame_mem, ii, w, h);
  const std::size_t rows_global = gpu_shapes_ ? std::size_t(h) * rows_local_ : round_up(h, rows_local_);
  s.dispatch("fct_integral_rows", k_rows_.get(), 1, &rows_global, &rows_local_);
  set_args(k_cols_.get(), "fct_integral_cols", ii, w, h);
  const std::size_t cols_global = round_up((std::size_t(w) + 1 + cols_lanes_ - 1) / cols_lanes_, cols_local_);
  s.dispatch("fct_integral_cols", k_cols_.get(), 1, &cols_global, &cols_local_);

  // The search: coarse around the start, fine around the coarse best (read on the device).
  if (input.search) {
    search(s, setup().coarse, 0, input.start, -1, l.coarse, kCoarseRecord, terms.offset, "fct_score_coarse",
           "fct_argmax_coarse");
    search(s, setup().fine, fine_first_, input.start, int(kCoarseRecord), l.fine, kFineRecord, terms.offset,
           "fct_score_fine", "fct_argmax_fine");
  }

  // The training features at the best position (the start without a search).
  const std::size_t n_pos = setup().positives.size(), samples = n_pos + n_neg;
  {
    const cl_mem bank_mem = bank_.get(), offs = offsets_.get(), negs = negatives_.get();
    const cl_int box_w = bank.box_w, box_h = bank.box_h, frame_w = setup().frame_width, frame_h = setup().frame_height;
    const cl_int bx = input.start.x, by = input.start.y, bw = input.search ? cl_int(kFineRecord) : -1;
    const cl_uint first_pos = static_cast<cl_uint>(positives_first_), n_pos_u = static_cast<cl_uint>(n_pos),
                  n_neg_u = static_cast<cl_uint>(n_neg), valid_u = static_cast<cl_uint>(l.valid),
                  features_u = static_cast<cl_uint>(l.features);
    set_args(k_features_.get(), "fct_features", ii, stride_, bank_mem, features_, per_item_, box_w, box_h, frame_w, frame_h, offs,
             first_pos, n_pos_u, negs, n_neg_u, bx, by, bw, results, valid_u, features_u);
    const std::size_t items = (std::size_t(features_) + per_item_ - 1) / per_item_;
    const std::size_t global[2] = {round_up(items, features_local_[0]), round_up(samples, features_local_[1])};
    s.dispatch("fct_features", k_features_.get(), 2, global, features_local_);
  }

  // One download: from the records (searches) or the valid flags on, to the last sample's features.
  const std::size_t begin = input.search ? 0 : l.valid, end = l.features + samples * features_;
  cl_event event = nullptr;
  AQV_CL_CHECK(clEnqueueReadBuffer(s.queue(), results, CL_FALSE, begin * sizeof(cl_int), (end - begin) * sizeof(cl_int),
                                   host_->data() + begin, 0, nullptr, &event));
  s.record("fct_read", event);
  s.keep_alive(host_);

  enqueued_ = true;
  last_search_ = input.search;
  last_start_ = input.start;
  last_negatives_ = n_neg;
}

fct::FrameResult ClFctScorer::collect() {
  fct::FrameResult r;
  if (!enqueued_) return r;
  const Layout l = layout();
  const cl_int* words = host_->data();
  auto as_float = [](cl_int bits) {
    float f = 0;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  };
  auto floats = [&](std::size_t at, std::size_t n) {
    std::vector<float> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = as_float(words[at + i]);
    return out;
  };
  r.coarse_best = r.best = last_start_;
  if (last_search_) {
    r.coarse_best = {words[kCoarseRecord], words[kCoarseRecord + 1]};
    r.coarse_score = as_float(words[kCoarseRecord + 2]);
    r.best = {words[kFineRecord], words[kFineRecord + 1]};
    r.score = as_float(words[kFineRecord + 2]);
    r.coarse_scores = floats(l.coarse, setup().coarse.size());
    r.fine_scores = floats(l.fine, setup().fine.size());
  }
  const std::size_t m = features_, n_pos = setup().positives.size();
  auto flags = [&](std::size_t at, std::size_t n) {
    std::vector<std::uint8_t> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(words[at + i]);
    return out;
  };
  r.positive_valid = flags(l.valid, n_pos);
  r.negative_valid = flags(l.valid + n_pos, last_negatives_);
  r.positive_features.assign(words + l.features, words + l.features + n_pos * m);
  r.negative_features.assign(words + l.features + n_pos * m, words + l.features + (n_pos + last_negatives_) * m);
  return r;
}

}  // namespace

std::unique_ptr<FctScorer> make(ClDevice& device, const FctScorer::Spec& spec) {
  return std::make_unique<ClFctScorer>(device, spec);
}

}  // namespace aquavis::opencl
