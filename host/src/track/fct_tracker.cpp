// The Fast Compressive Tracker (Zhang, Zhang & Yang, TPAMI 2014) with the Kalman prediction of the
// amphibious-robot paper: each frame the search starts where the filter predicts the target's centre;
// one FctScorer submission does the integral image, the coarse-to-fine search and the training
// features; the naive-Bayes classifier learns on the host from those features. A best score below
// min_confidence times the typical score makes the frame PREDICTED (the box coasts on the prediction,
// nothing is learnt); more than max_predicted such frames in a row make the target LOST, and the search
// then stays around the last position until a confident frame.
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/kalman.hpp"
#include "aquavis/tracker.hpp"
#include "host_frame.hpp"
#include "initial_box.hpp"
#include "aquavis/ops/fct_scorer.hpp"

namespace aquavis {

std::string_view to_string(TrackState state) {
  switch (state) {
    case TrackState::tracking: return "tracking";
    case TrackState::predicted: return "predicted";
    case TrackState::lost: return "lost";
  }
  return "unknown";
}

namespace {

namespace fct = reference::fct;

class FctTracker final : public Tracker {
 public:
  FctTracker(Device& device, const FctParams& params)
      : device_(device), params_(params), kalman_(params.kalman, params.process_noise, params.measurement_noise, params.still_step_rate,
                                   params.innovation_gate),
        rng_(params.seed), host_frame_(device) {
    validate(params_);
    ring_ = fct::offsets_in_ring(params_.negative_inner, params_.negative_outer);
    stream_ = device_.create_stream();
  }

  using Tracker::init, Tracker::update;

  TrackResult init(const TrackerFrame& frame, const Box& box) override {
    check_frame(frame);
    const ImageDesc& desc = frame.image.desc();
    const int W = desc.width, H = desc.height;
    const Box clipped = clip_initial_box(box, desc);
    box_w_ = std::clamp(int(std::lround(clipped.w)), 1, W);
    box_h_ = std::clamp(int(std::lround(clipped.h)), 1, H);
    desc_ = desc;
    scorer_ = make_fct_scorer(device_, fct::make_frame_setup(W, H, box_w_, box_h_, params_), desc.channels);
    classifier_ = fct::Classifier{};
    const fct::Position start = clamp_position(clipped.cx(), clipped.cy());
    const fct::FrameResult r = run(frame.image, {start, false, choose_negatives()});
    learn(r);
    if (!classifier_.trained)
      throw Error(ErrorKind::invalid_argument, "the initial box " + aquavis::describe(box) + " leaves no room in the frame for background samples");
    kalman_.reset(centre(start));
    misses_ = 0;
    typical_.reset();
    last_ = {clipped, 0.0, TrackState::tracking};
    return last_;
  }

  TrackResult update(const TrackerFrame& frame) override {
    check_frame(frame);
    check_update_desc(frame.image.desc());
    const Point2 predicted = kalman_.predict();
    const fct::Position start = clamp_position(predicted.x, predicted.y);
    const fct::FrameResult r = run(frame.image, {start, true, choose_negatives()});
    // The first search fixes the typical score; a non-positive one (a target no better than its
    // surroundings) makes every frame count as confident rather than dividing by it.
    if (!typical_) typical_ = r.score;
    last_.score = *typical_ > 0 ? r.score / *typical_ : 1.0;
    if (last_.score >= params_.min_confidence) {
      misses_ = 0;
      kalman_.correct(centre(r.best));
      learn(r);
      if (*typical_ > 0) *typical_ += params_.confidence_memory * (r.score - *typical_);
      last_.box = box_at(r.best);
      last_.state = TrackState::tracking;
    } else if (++misses_ > params_.max_predicted) {
      // Lost: the prediction is no longer trusted; keep looking where the target was last seen.
      if (last_.state != TrackState::lost) kalman_.reset(centre(clamp_position(last_.box.cx(), last_.box.cy())));
      last_.state = TrackState::lost;
    } else {
      last_.box = box_at(start);
      last_.state = TrackState::predicted;
    }
    return last_;
  }

  std::vector<DispatchTiming> last_timings() const override { return timings_; }
  std::string describe() const override { return "fct"; }

 protected:
  const DeviceImage& upload_host_frame(ConstImageView frame, bool starting) override {
    if (!starting) check_update_desc(frame.desc);
    return host_frame_.upload(*stream_, frame);
  }

 private:
  void check_update_desc(const ImageDesc& desc) const {
    if (!scorer_) throw Error(ErrorKind::invalid_argument, "the tracker was not started (init) before update");
    if (!(desc == desc_))
      throw Error(ErrorKind::invalid_argument, "frame is " + to_string(desc) + " but the tracker started on " + to_string(desc_));
  }

  // The integer top-left of a box centred at (cx, cy), kept inside the frame.
  fct::Position clamp_position(double cx, double cy) const {
    const int x = int(std::lround(cx - box_w_ / 2.0)), y = int(std::lround(cy - box_h_ / 2.0));
    return {std::clamp(x, 0, desc_.width - box_w_), std::clamp(y, 0, desc_.height - box_h_)};
  }
  Point2 centre(fct::Position p) const { return {p.x + box_w_ / 2.0, p.y + box_h_ / 2.0}; }
  Box box_at(fct::Position p) const { return {double(p.x), double(p.y), double(box_w_), double(box_h_)}; }

  std::vector<fct::Offset> choose_negatives() {  // a fresh random subset of the ring every frame
    std::vector<fct::Offset> ring = ring_;
    const std::size_t n = std::min(ring.size(), std::size_t(params_.max_negatives));
    for (std::size_t i = 0; i < n; ++i) std::swap(ring[i], ring[i + rng_() % (ring.size() - i)]);
    ring.resize(n);
    return ring;
  }

  // One submission: the host frame's upload when there is one (upload_host_frame), the scorer's work.
  fct::FrameResult run(const DeviceImage& frame, const fct::FrameInput& input) {
    scorer_->enqueue(*stream_, frame, input.search ? terms_ : fct::ScoreTerms{}, input);
    stream_->finish();
    timings_ = stream_->timings();
    return scorer_->collect();
  }

  void learn(const fct::FrameResult& r) {
    const std::size_t m = std::size_t(params_.features);
    auto valid_rows = [&](const std::vector<std::int32_t>& values, const std::vector<std::uint8_t>& valid) {
      std::vector<std::int32_t> rows;
      for (std::size_t i = 0; i < valid.size(); ++i)
        if (valid[i]) rows.insert(rows.end(), values.begin() + long(i * m), values.begin() + long((i + 1) * m));
      return rows;
    };
    classifier_.update(valid_rows(r.positive_features, r.positive_valid), valid_rows(r.negative_features, r.negative_valid),
                       params_.features, params_.learning_rate);
    if (classifier_.trained) terms_ = classifier_.terms(params_.min_sigma);
  }

  Device& device_;
  FctParams params_;
  KalmanPredictor kalman_;
  std::mt19937 rng_;
  std::vector<fct::Offset> ring_;
  ImageDesc desc_{};
  int box_w_ = 0, box_h_ = 0;
  std::unique_ptr<FctScorer> scorer_;
  HostFrameImage host_frame_;
  std::unique_ptr<Stream> stream_;
  std::vector<DispatchTiming> timings_;
  fct::Classifier classifier_;
  fct::ScoreTerms terms_;
  int misses_ = 0;
  std::optional<double> typical_;  // the typical best score of the tracked frames
  TrackResult last_;
};

}  // namespace

std::unique_ptr<Tracker> make_fct_tracker(Device& device, const FctParams& params) {
  return std::make_unique<FctTracker>(device, params);
}

}  // namespace aquavis
