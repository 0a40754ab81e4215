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
#include "aquavis/param_ranges.hpp"
#include "aquavis/siam_backbone.hpp"
#include "aquavis/tracker.hpp"
#include "host_frame.hpp"
#include "initial_box.hpp"
#include "siam_head.hpp"
#include "aquavis/ops/siam_features.hpp"
#include "aquavis/ops/cross_correlation.hpp"

namespace aquavis {

// Every field against its key's range (param_ranges.cpp, as the dump shows it); the rules between two
// fields by hand.
void validate(const SiamParams& p) {
  const std::string_view stage = "siam tracker";
  auto range = [&](double value, std::string_view key, std::string_view name) { check_param_range(stage, value, key, name); };
  auto require = [&](bool ok, const std::string& what) {
    if (!ok) throw Error(ErrorKind::invalid_argument, std::string(stage) + ": " + what);
  };
  range(p.exemplar_cells, "track.siam.exemplar_cells", "exemplar_cells");
  range(p.search_cells, "track.siam.search_cells", "search_cells");
  require(p.search_cells > p.exemplar_cells, "search_cells must be > exemplar_cells");
  const ParamSpec& ratios = param_spec("track.siam.anchor_ratios");
  require(!p.anchor_ratios.empty() && p.anchor_ratios.size() <= ratios.max_items,
          "anchor_ratios must hold 1.." + std::to_string(ratios.max_items) + " ratios");
  for (double r : p.anchor_ratios)
    require(std::isfinite(r) && ratios.range->contains(r), "anchor_ratios must be " + ratios.range->requirement());
  range(p.context, "track.siam.context", "context");
  range(p.background_offset, "track.siam.background_offset", "background_offset");
  range(p.mask_margin, "track.siam.mask_margin", "mask_margin");
  range(p.penalty_k, "track.siam.penalty_k", "penalty_k");
  range(p.window_influence, "track.siam.window_influence", "window_influence");
  range(p.size_rate, "track.siam.size_rate", "size_rate");
  range(p.max_shift, "track.siam.max_shift", "max_shift");
  range(p.max_scale_step, "track.siam.max_scale_step", "max_scale_step");
  range(p.nms_iou, "track.siam.nms_iou", "nms_iou");
  range(p.nms_candidates, "track.siam.nms_candidates", "nms_candidates");
  range(p.refresh_rate, "track.siam.refresh_rate", "refresh_rate");
  range(p.refresh_interval, "track.siam.refresh_interval", "refresh_interval");
  range(p.refresh_score, "track.siam.refresh_score", "refresh_score");
  range(p.distractor_ratio, "track.siam.distractor_ratio", "distractor_ratio");
  range(p.min_score, "track.siam.min_score", "min_score");
  range(p.max_predicted, "track.state.max_predicted", "max_predicted");
  range(p.process_noise, "track.kalman.process_noise", "process_noise");
  range(p.measurement_noise, "track.kalman.measurement_noise", "measurement_noise");
  range(p.still_step_rate, "track.kalman.still_step_rate", "still_step_rate");
}

namespace {

constexpr int kBackgroundCrops = 4;  // left, right, above, below

// Where the feature maps come from: the hand-made features on the device, or an ONNX backbone on the
// host whose maps are uploaded. Either way the maps land in device tensors for the correlations.
class MapSource {
 public:
  virtual ~MapSource() = default;
  virtual int channels() const = 0;
  virtual int exemplar_cells() const = 0;
  virtual int search_cells() const = 0;
  // The frame the next enqueue_maps calls crop, on the device and on the host (both kept until the next
  // set_frame; the caller keeps them alive until then).
  virtual void set_frame(const DeviceImage& image, ConstImageView host, reference::siam::FillColour fill) = 0;
  virtual void enqueue_maps(Stream& stream, const std::vector<reference::siam::CropWindow>& crops, bool exemplar, DeviceTensor& out) = 0;
};

class HandmadeMaps final : public MapSource {
 public:
  HandmadeMaps(Device& device, const ImageDesc& desc, const SiamParams& p, int max_exemplars)
      : exemplar_(make_siam_features(device, desc, p.exemplar_cells, max_exemplars)),
        search_(make_siam_features(device, desc, p.search_cells, 1)) {}
  int channels() const override { return AQV_SIAM_CHANNELS; }
  int exemplar_cells() const override { return exemplar_->cells(); }
  int search_cells() const override { return search_->cells(); }
  void set_frame(const DeviceImage& image, ConstImageView, reference::siam::FillColour fill) override {
    image_ = &image;
    fill_ = fill;
  }
  void enqueue_maps(Stream& stream, const std::vector<reference::siam::CropWindow>& crops, bool exemplar, DeviceTensor& out) override {
    (exemplar ? exemplar_ : search_)->enqueue(stream, *image_, crops, fill_, out);
  }

 private:
  const DeviceImage* image_ = nullptr;
  std::unique_ptr<SiamFeatures> exemplar_, search_;
  reference::siam::FillColour fill_{};
};

class BackboneMaps final : public MapSource {
 public:
  // `backbone`: the tracker's, loaded when it was made; it outlives these maps.
  BackboneMaps(Device& device, const ImageDesc& desc, const SiamParams& p, OnnxBackbone& backbone)
      : device_(device), backbone_(backbone), exemplar_samples_(p.exemplar_cells * AQV_SIAM_CELL),
        search_samples_(p.search_cells * AQV_SIAM_CELL) {
    HostImage probe(ImageDesc{exemplar_samples_, exemplar_samples_, desc.channels, PixelFormat::u8});
    const FeatureMaps z = backbone_.features(probe.view());
    probe = HostImage(ImageDesc{search_samples_, search_samples_, desc.channels, PixelFormat::u8});
    const FeatureMaps x = backbone_.features(probe.view());
    if (z.height != z.width || x.height != x.width || x.height <= z.height || x.channels != z.channels || z.height > AQV_XCORR_MAX_TEMPLATE)
      throw Error(ErrorKind::invalid_argument, "siam backbone " + p.backbone_onnx + " maps a " + std::to_string(exemplar_samples_) +
                                                   " px exemplar to " + std::to_string(z.width) + "x" + std::to_string(z.height) +
                                                   " and a " + std::to_string(search_samples_) + " px search to " + std::to_string(x.width) +
                                                   "x" + std::to_string(x.height) + ": need square maps, the search's larger");
    channels_ = z.channels;
    exemplar_cells_ = z.height;
    search_cells_ = x.height;
  }
  int channels() const override { return channels_; }
  int exemplar_cells() const override { return exemplar_cells_; }
  int search_cells() const override { return search_cells_; }
  void set_frame(const DeviceImage&, ConstImageView host, reference::siam::FillColour fill) override {
    frame_ = host;
    fill_ = fill;
  }
  void enqueue_maps(Stream& stream, const std::vector<reference::siam::CropWindow>& crops, bool exemplar, DeviceTensor& out) override {
    const int samples = exemplar ? exemplar_samples_ : search_samples_;
    std::vector<float>& host = exemplar ? exemplar_host_ : search_host_;
    host.resize(static_cast<std::size_t>(out.shape().elements()));
    const std::size_t map = host.size() / std::size_t(out.shape().count);
    for (std::size_t i = 0; i < crops.size(); ++i) {
      const FeatureMaps f = backbone_.features(crop_pixels(frame_, crops[i], fill_, samples).view());
      std::copy(f.values.begin(), f.values.end(), host.begin() + long(i * map));
    }
    device_.upload_tensor(stream, host.data(), out);
  }

 private:
  Device& device_;
  OnnxBackbone& backbone_;
  int exemplar_samples_, search_samples_, channels_ = 0, exemplar_cells_ = 0, search_cells_ = 0;
  ConstImageView frame_;
  reference::siam::FillColour fill_{};
  std::vector<float> exemplar_host_, search_host_;
};

class SiamTracker final : public Tracker {
 public:
  SiamTracker(Device& device, const SiamParams& params)
      : device_(device), params_(params), kalman_(params.kalman, params.process_noise, params.measurement_noise, params.still_step_rate),
        host_frame_(device) {
    validate(params_);
    // The weights are read now, so that a missing or broken file fails at start-up (exit 3 or 2), not at
    // the first frame the tracker starts on (in `run`, the first wake, frames later).
    if (!params_.backbone_onnx.empty()) backbone_ = std::make_unique<OnnxBackbone>(params_.backbone_onnx);
    k_ = int(params_.anchor_ratios.size());
    stream_ = device_.create_stream();
  }

  using Tracker::init, Tracker::update;

  TrackResult init(const TrackerFrame& frame, const Box& box) override {
    check_frame(frame);
    timings_.clear();
    const ImageDesc& desc = frame.image.desc();
    const Box clipped = clip_initial_box(box, desc);
    if (!(desc == desc_)) plan(desc);
    box_ = clipped;
    set_frame(frame);
    learn(1.0);
    kalman_.reset({box_.cx(), box_.cy()});
    misses_ = since_refresh_ = 0;
    last_ = {box_, 1.0, TrackState::tracking};
    return last_;
  }

  TrackResult update(const TrackerFrame& frame) override {
    check_frame(frame);
    check_update_desc(frame.image.desc());
    timings_.clear();
    const Point2 predicted = kalman_.predict();
    siam::SearchWindow window;
    window.cx = std::clamp(predicted.x, 0.0, double(desc_.width));
    window.cy = std::clamp(predicted.y, 0.0, double(desc_.height));
    const double search_side = siam::context_side(box_.w, box_.h, params_.context) * params_.search_cells / params_.exemplar_cells;
    window.step = search_side / (params_.search_cells * AQV_SIAM_CELL);
    set_frame(frame);
    maps_->enqueue_maps(*stream_, {reference::siam::crop_around(window.cx - 0.5, window.cy - 0.5, search_side, search_side, params_.search_cells)},
                        false, *search_maps_);
    classify_->enqueue(*stream_, *cls_kernels_, *search_maps_, *cls_out_);
    regress_->enqueue(*stream_, *reg_kernels_, *search_maps_, *reg_out_);
    device_.download_tensor(*stream_, *cls_out_, cls_.data());
    device_.download_tensor(*stream_, *reg_out_, reg_.data());
    finish();
    const siam::Selection s = siam::select_proposal(cls_, reg_, kernels_, R_, stride_, window, box_, params_);
    last_.score = s.best.score;
    if (s.best.score >= params_.min_score) {
      misses_ = 0;
      const double rate = s.best.penalty * std::clamp(s.best.score, 0.0, 1.0) * params_.size_rate;
      const double w = box_.w * (1 - rate) + s.best.box.w * rate, h = box_.h * (1 - rate) + s.best.box.h * rate;
      place(s.best.box.cx(), s.best.box.cy(), w, h);
      kalman_.correct({box_.cx(), box_.cy()});
      ++since_refresh_;
      if (params_.refresh_rate > 0 && since_refresh_ >= params_.refresh_interval && s.best.score >= params_.refresh_score &&
          s.distractor < params_.distractor_ratio * s.best.score) {
        // One refresh stands for the interval's frames: the same decay as refreshing each of them.
        learn(1 - std::pow(1 - params_.refresh_rate, since_refresh_));
        since_refresh_ = 0;
      }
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

  std::vector<DispatchTiming> last_timings() const override { return timings_; }
  std::string describe() const override {
    return params_.backbone_onnx.empty() ? "siam (hand-made features)" : "siam (ONNX backbone " + params_.backbone_onnx + ")";
  }
  // mean_colour (the crops' fill) and the ONNX backbone's crops read the frame on the host.
  bool uses_host_pixels() const override { return true; }

 protected:
  const DeviceImage& upload_host_frame(ConstImageView frame, bool starting) override {
    if (!starting) check_update_desc(frame.desc);
    return host_frame_.upload(*stream_, frame);
  }

 private:
  void check_update_desc(const ImageDesc& desc) const {
    if (!maps_) throw Error(ErrorKind::invalid_argument, "the tracker was not started (init) before update");
    if (!(desc == desc_))
      throw Error(ErrorKind::invalid_argument, "frame is " + to_string(desc) + " but the tracker started on " + to_string(desc_));
  }

  void finish() {  // submits what is recorded and keeps its timings among the call's
    stream_->finish();
    const std::vector<DispatchTiming> t = stream_->timings();
    timings_.insert(timings_.end(), t.begin(), t.end());
  }

  // The frame for the maps and its mean colour; its host pixels downloaded (one submission) when the
  // caller had none.
  void set_frame(const TrackerFrame& frame) {
    ConstImageView host = frame.host;
    if (host.data == nullptr) {
      if (!(host_pixels_.desc == frame.image.desc())) host_pixels_ = HostImage(frame.image.desc());
      device_.download(*stream_, frame.image, host_pixels_.view());
      finish();
      host = host_pixels_.view();
    }
    maps_->set_frame(frame.image, host, reference::siam::mean_colour(host));
  }

  void plan(const ImageDesc& desc) {
    // Work recorded for the old plan (the last refresh's kernel uploads) runs before its tensors go.
    if (maps_) stream_->finish();
    desc_ = desc;
    const int exemplars = k_ * (1 + kBackgroundCrops);
    if (params_.backbone_onnx.empty()) maps_ = std::make_unique<HandmadeMaps>(device_, desc, params_, exemplars);
    else maps_ = std::make_unique<BackboneMaps>(device_, desc, params_, *backbone_);
    C_ = maps_->channels();
    n_ = maps_->exemplar_cells();
    N_ = maps_->search_cells();
    R_ = N_ - n_ + 1;
    // Crop samples between neighbouring response locations: 8 for the hand-made cells.
    stride_ = double((params_.search_cells - params_.exemplar_cells) * AQV_SIAM_CELL) / (N_ - n_);
    exemplar_maps_ = device_.create_tensor({exemplars, C_, n_, n_});
    search_maps_ = device_.create_tensor({1, C_, N_, N_});
    reference::XCorrPlan p;
    p.mode = reference::XCorrMode::up_channel;
    p.channels = C_;
    p.template_height = p.template_width = n_;
    p.search_height = p.search_width = N_;
    p.out_channels = 2 * k_;
    classify_ = make_xcorr(device_, p);
    cls_kernels_ = device_.create_tensor(p.template_shape());
    cls_out_ = device_.create_tensor(p.output_shape());
    p.out_channels = 4 * k_;
    regress_ = make_xcorr(device_, p);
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
      for (int c = 0; c <= kBackgroundCrops; ++c)
        crops.push_back(reference::siam::crop_around(cx + dx[c], cy + dy[c], w, h, params_.exemplar_cells));
    }
    maps_->enqueue_maps(*stream_, crops, true, *exemplar_maps_);
    device_.download_tensor(*stream_, *exemplar_maps_, exemplar_values_.data());
    finish();
    const std::size_t map = std::size_t(C_) * std::size_t(n_ * n_);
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
    kernels_ = siam::make_kernels(templates_, backgrounds_, masks, k_, C_, n_);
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
  int k_ = 0, C_ = 0, n_ = 0, N_ = 0, R_ = 0;  // anchors, map channels, exemplar/search/response cells
  double stride_ = AQV_SIAM_CELL;
  ImageDesc desc_{0, 0, 0, PixelFormat::u8};
  HostFrameImage host_frame_;
  HostImage host_pixels_;  // the frame downloaded when the caller gave no host pixels
  std::unique_ptr<Stream> stream_;
  std::unique_ptr<OnnxBackbone> backbone_;  // declared before maps_, which use it: destroyed after them
  std::unique_ptr<MapSource> maps_;
  std::unique_ptr<DeviceTensor> exemplar_maps_, search_maps_, cls_kernels_, reg_kernels_, cls_out_, reg_out_;
  std::unique_ptr<CrossCorrelation> classify_, regress_;
  std::vector<float> exemplar_values_, templates_, backgrounds_, cls_, reg_;
  siam::AnchorKernels kernels_;
  Box box_;
  int misses_ = 0, since_refresh_ = 0;  // frames since the last template refresh
  TrackResult last_;
  std::vector<DispatchTiming> timings_;
};

}  // namespace

std::unique_ptr<Tracker> make_siam_tracker(Device& device, const SiamParams& params) {
  return std::make_unique<SiamTracker>(device, params);
}

}  // namespace aquavis
