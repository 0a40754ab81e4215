// The SiamRPN-style tracker without trained weights. Per frame, one submission on the device: the
// search crop's feature maps, then the up-channel correlations with the 2k classification and the 4k
// regression kernels; only the 17 x 17 x 6k responses come back, and the host picks the box
// (siam_head.hpp). The kernels are made from the exemplar maps of the first frame (one exemplar per
// anchor shape, plus four displaced crops for the background), and refreshed on confident frames.
#include <algorithm>
#include <cmath>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/kalman.hpp"
#include "aquavis/tracker.hpp"
#include "initial_box.hpp"
#include "siam_head.hpp"

namespace aquavis {

void validate(const SiamParams& p) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error(ErrorKind::invalid_argument, "siam tracker: " + what);
  };
  require(p.exemplar_cells >= 4 && p.exemplar_cells <= AQV_XCORR_MAX_TEMPLATE, "exemplar_cells must be in 4.." + std::to_string(AQV_XCORR_MAX_TEMPLATE));
  require(p.search_cells > p.exemplar_cells && p.search_cells <= 64, "search_cells must be in (exemplar_cells, 64]");
  require(!p.anchor_ratios.empty() && p.anchor_ratios.size() <= 12, "anchor_ratios must hold 1..12 ratios");
  for (double r : p.anchor_ratios) require(std::isfinite(r) && r > 0, "anchor_ratios must be positive");
  require(p.context >= 0 && p.context <= 4, "context must be in [0, 4]");
  require(p.background_offset > 0 && p.background_offset <= 2, "background_offset must be in (0, 2]");
  require(p.penalty_k >= 0, "penalty_k must be >= 0");
  require(p.window_influence >= 0 && p.window_influence <= 1, "window_influence must be in [0, 1]");
  require(p.size_rate >= 0 && p.size_rate <= 1, "size_rate must be in [0, 1]");
  require(p.max_shift > 0 && p.max_scale_step >= 0 && p.max_scale_step < 1, "max_shift must be > 0 and max_scale_step in [0, 1)");
  require(p.nms_iou > 0 && p.nms_iou <= 1 && p.nms_candidates >= 1, "nms_iou must be in (0, 1] and nms_candidates >= 1");
  require(p.refresh_rate >= 0 && p.refresh_rate <= 1, "refresh_rate must be in [0, 1]");
  require(p.max_predicted >= 0, "max_predicted must be >= 0");
  require(p.process_noise > 0 && p.measurement_noise > 0, "process_noise and measurement_noise must be > 0");
}

namespace {

constexpr int kBackgroundCrops = 4;  // left, right, above, below

class SiamTracker final : public Tracker {
 public:
  SiamTracker(Device& device, const SiamParams& params)
      : device_(device), params_(params), kalman_(params.kalman, params.process_noise, params.measurement_noise) {
    validate(params_);
    if (!params_.backbone_onnx.empty())
      throw Error(ErrorKind::invalid_argument, "siam tracker: an ONNX backbone goes through make_siam_tracker_with_backbone");
    k_ = int(params_.anchor_ratios.size());
    n_ = params_.exemplar_cells;
    N_ = params_.search_cells;
    R_ = N_ - n_ + 1;
  }

  TrackResult init(ConstImageView frame, const Box& box) override {
    check_view(frame, "tracker frame");
    const Box clipped = clip_initial_box(box, frame.desc);
    if (!(frame.desc == desc_)) plan(frame.desc);
    box_ = clipped;
    device_.upload(*stream_, frame, *image_);
    fill_ = reference::siam::mean_colour(frame);
    learn(1.0);
    kalman_.reset({box_.cx(), box_.cy()});
    misses_ = 0;
    last_ = {box_, 1.0, TrackState::tracking};
    return last_;
  }

  TrackResult update(ConstImageView frame) override {
    if (!stream_) throw Error(ErrorKind::invalid_argument, "the tracker was not started (init) before update");
    check_view(frame, "tracker frame");
    if (!(frame.desc == desc_))
      throw Error(ErrorKind::invalid_argument, "frame is " + to_string(frame.desc) + " but the tracker started on " + to_string(desc_));
    const Point2 predicted = kalman_.predict();
    siam::SearchWindow window;
    window.cx = std::clamp(predicted.x, 0.0, double(desc_.width));
    window.cy = std::clamp(predicted.y, 0.0, double(desc_.height));
    const double search_side = siam::context_side(box_.w, box_.h, params_.context) * N_ / n_;
    window.step = search_side / (N_ * AQV_SIAM_CELL);
    fill_ = reference::siam::mean_colour(frame);
    device_.upload(*stream_, frame, *image_);
    search_features_->enqueue(*stream_, *image_, {reference::siam::crop_around(window.cx - 0.5, window.cy - 0.5, search_side, search_side, N_)},
                              fill_, *search_maps_);
    classify_->enqueue(*stream_, *cls_kernels_, *search_maps_, *cls_out_);
    regress_->enqueue(*stream_, *reg_kernels_, *search_maps_, *reg_out_);
    device_.download_tensor(*stream_, *cls_out_, cls_.data());
    device_.download_tensor(*stream_, *reg_out_, reg_.data());
    stream_->finish();
    const siam::Selection s = siam::select_proposal(cls_, reg_, kernels_, R_, window, box_, params_);
    last_.score = s.best.score;
    if (s.best.score >= params_.min_score) {
      misses_ = 0;
      const double rate = s.best.penalty * std::clamp(s.best.score, 0.0, 1.0) * params_.size_rate;
      const double w = box_.w * (1 - rate) + s.best.box.w * rate, h = box_.h * (1 - rate) + s.best.box.h * rate;
      place(s.best.box.cx(), s.best.box.cy(), w, h);
      kalman_.correct({box_.cx(), box_.cy()});
      if (params_.refresh_rate > 0 && s.best.score >= params_.refresh_score && s.distractor < params_.distractor_ratio * s.best.score)
        learn(params_.refresh_rate);
      last_.state = TrackState::tracking;
    } else if (++misses_ > params_.max_predicted) {
      if (last_.state != TrackState::lost) kalman_.reset({box_.cx(), box_.cy()});  // search where it was last seen
      last_.state = TrackState::lost;
    } else {
      place(predicted.x, predicted.y, box_.w, box_.h);
      last_.state = TrackState::predicted;
    }
    last_.box = inside_frame(box_);
    return last_;
  }

 private:
  void plan(const ImageDesc& desc) {
    desc_ = desc;
    stream_ = device_.create_stream();
    image_ = device_.create_image(desc);
    const int exemplars = k_ * (1 + kBackgroundCrops);
    exemplar_features_ = device_.create_siam_features(desc, n_, exemplars);
    search_features_ = device_.create_siam_features(desc, N_, 1);
    exemplar_maps_ = device_.create_tensor({exemplars, AQV_SIAM_CHANNELS, n_, n_});
    search_maps_ = device_.create_tensor({1, AQV_SIAM_CHANNELS, N_, N_});
    reference::XCorrPlan p;
    p.mode = reference::XCorrMode::up_channel;
    p.channels = AQV_SIAM_CHANNELS;
    p.template_height = p.template_width = n_;
    p.search_height = p.search_width = N_;
    p.out_channels = 2 * k_;
    classify_ = device_.create_xcorr(p);
    cls_kernels_ = device_.create_tensor(p.template_shape());
    cls_out_ = device_.create_tensor(p.output_shape());
    p.out_channels = 4 * k_;
    regress_ = device_.create_xcorr(p);
    reg_kernels_ = device_.create_tensor(p.template_shape());
    reg_out_ = device_.create_tensor(p.output_shape());
    cls_.resize(std::size_t(2 * k_ * R_ * R_));
    reg_.resize(std::size_t(4 * k_ * R_ * R_));
    exemplar_values_.resize(static_cast<std::size_t>(exemplar_maps_->shape().elements()));
    templates_.clear();
    backgrounds_.clear();
  }

  // The exemplar maps at the current box (the image on the device is the current frame), blended into
  // the templates with weight `rate` (1: replace), then new kernels on the device.
  void learn(double rate) {
    const double side = siam::context_side(box_.w, box_.h, params_.context);
    const double offset = params_.background_offset * side;
    const std::vector<Box> shapes = siam::anchor_shapes(box_, params_.anchor_ratios);
    std::vector<reference::siam::CropWindow> crops;
    const double cx = box_.cx() - 0.5, cy = box_.cy() - 0.5;  // pixel-centre coordinates
    const double dx[1 + kBackgroundCrops] = {0, -offset, offset, 0, 0}, dy[1 + kBackgroundCrops] = {0, 0, 0, -offset, offset};
    for (const Box& a : shapes) {
      // The window that makes a box_-shaped target look a-shaped at the search's scale.
      const double w = side * box_.w / a.w, h = side * box_.h / a.h;
      for (int c = 0; c <= kBackgroundCrops; ++c) crops.push_back(reference::siam::crop_around(cx + dx[c], cy + dy[c], w, h, n_));
    }
    exemplar_features_->enqueue(*stream_, *image_, crops, fill_, *exemplar_maps_);
    device_.download_tensor(*stream_, *exemplar_maps_, exemplar_values_.data());
    stream_->finish();
    const std::size_t map = std::size_t(AQV_SIAM_CHANNELS) * std::size_t(n_ * n_);
    std::vector<float> templates(map * std::size_t(k_)), backgrounds(map * std::size_t(k_), 0.0f);
    for (int a = 0; a < k_; ++a) {
      const float* base = exemplar_values_.data() + std::size_t(a * (1 + kBackgroundCrops)) * map;
      std::copy(base, base + map, templates.begin() + long(std::size_t(a) * map));
      for (int c = 1; c <= kBackgroundCrops; ++c)
        for (std::size_t i = 0; i < map; ++i) backgrounds[std::size_t(a) * map + i] += base[std::size_t(c) * map + i] / kBackgroundCrops;
    }
    if (rate >= 1 || templates_.empty()) {
      templates_ = std::move(templates);
      backgrounds_ = std::move(backgrounds);
    } else {
      const float r = float(rate);
      for (std::size_t i = 0; i < templates_.size(); ++i) {
        templates_[i] += r * (templates[i] - templates_[i]);
        backgrounds_[i] += r * (backgrounds[i] - backgrounds_[i]);
      }
    }
    std::vector<float> masks;
    for (const Box& a : shapes) {  // the anchor's box in its exemplar, in cells, plus a margin
      const std::vector<float> m = siam::box_mask(n_ * a.w / side + params_.mask_margin, n_ * a.h / side + params_.mask_margin, n_);
      masks.insert(masks.end(), m.begin(), m.end());
    }
    kernels_ = siam::make_kernels(templates_, backgrounds_, masks, k_, AQV_SIAM_CHANNELS, n_);
    device_.upload_tensor(*stream_, kernels_.classification.data(), *cls_kernels_);
    device_.upload_tensor(*stream_, kernels_.regression.data(), *reg_kernels_);
  }

  // The target's state: centre kept in the frame, size between 4 px and the frame.
  void place(double cx, double cy, double w, double h) {
    w = std::clamp(w, 4.0, double(desc_.width));
    h = std::clamp(h, 4.0, double(desc_.height));
    cx = std::clamp(cx, 0.0, double(desc_.width));
    cy = std::clamp(cy, 0.0, double(desc_.height));
    box_ = {cx - w / 2, cy - h / 2, w, h};
  }
  Box inside_frame(const Box& b) const {
    const double x0 = std::clamp(b.x, 0.0, desc_.width - 1.0), y0 = std::clamp(b.y, 0.0, desc_.height - 1.0);
    const double x1 = std::clamp(b.x + b.w, x0 + 1, double(desc_.width)), y1 = std::clamp(b.y + b.h, y0 + 1, double(desc_.height));
    return {x0, y0, x1 - x0, y1 - y0};
  }

  Device& device_;
  SiamParams params_;
  KalmanPredictor kalman_;
  int k_ = 0, n_ = 0, N_ = 0, R_ = 0;
  ImageDesc desc_{0, 0, 0, PixelFormat::u8};
  std::unique_ptr<Stream> stream_;
  std::unique_ptr<DeviceImage> image_;
  std::unique_ptr<SiamFeatures> exemplar_features_, search_features_;
  std::unique_ptr<DeviceTensor> exemplar_maps_, search_maps_, cls_kernels_, reg_kernels_, cls_out_, reg_out_;
  std::unique_ptr<CrossCorrelation> classify_, regress_;
  std::vector<float> exemplar_values_, templates_, backgrounds_, cls_, reg_;
  siam::AnchorKernels kernels_;
  reference::siam::FillColour fill_{};
  Box box_;
  int misses_ = 0;
  TrackResult last_;
};

}  // namespace

std::unique_ptr<Tracker> make_siam_tracker(Device& device, const SiamParams& params) {
  return std::make_unique<SiamTracker>(device, params);
}

}  // namespace aquavis
