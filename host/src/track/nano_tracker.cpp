// The nano tracker: NanoTrack v2's trained networks (nano_model.hpp: OpenCV DNN on the host CPU, or
// aquavis's kernels on the tracker's device) with the model's published tracking procedure (SiamTrackers,
// NanoTrack/nanotrack/tracker/nano_tracker.py; pysot's get_subwindow for the crops). Per frame: one search
// crop around the last centre (on the host), one backbone run on it (the template's features are kept
// from init), the head, then the box from the best grid point on the host.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include <opencv2/imgproc.hpp>

#include "aquavis/error.hpp"
#include "aquavis/nano_params.hpp"
#include "aquavis/param_ranges.hpp"
#include "aquavis/tracker.hpp"
#include "initial_box.hpp"
#include "nano_model.hpp"

namespace aquavis {

void validate(const NanoParams& p) {
  const std::string_view stage = "nano tracker";
  auto range = [&](double value, std::string_view key, std::string_view name) { check_param_range(stage, value, key, name); };
  range(p.context, "track.nano.context", "context");
  range(p.window_influence, "track.nano.window_influence", "window_influence");
  range(p.penalty_k, "track.nano.penalty_k", "penalty_k");
  range(p.size_rate, "track.nano.size_rate", "size_rate");
  range(p.min_size, "track.nano.min_size", "min_size");
  range(p.min_score, "track.nano.min_score", "min_score");
  range(p.max_predicted, "track.state.max_predicted", "max_predicted");
}

namespace {

using nano::kExemplarSize, nano::kInstanceSize, nano::kScoreSize, nano::kStride;
constexpr int kCells = kScoreSize * kScoreSize;

class NanoTracker final : public Tracker {
 public:
  NanoTracker(Device& device, const NanoParams& params)
      : device_(device), params_(params), engine_(nano::make_engine((validate(params), nano::read_model_files(params.model)), params.engine, device)) {
    // The reference's window: np.outer(np.hanning(16), np.hanning(16)), hanning(n) = 0.5 - 0.5 cos(2 pi n / 15).
    std::array<double, kScoreSize> hann{};
    for (int i = 0; i < kScoreSize; ++i) hann[std::size_t(i)] = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * i / (kScoreSize - 1));
    for (int y = 0; y < kScoreSize; ++y)
      for (int x = 0; x < kScoreSize; ++x) window_[std::size_t(y * kScoreSize + x)] = hann[std::size_t(y)] * hann[std::size_t(x)];
    stream_ = device_.create_stream();
  }

  using Tracker::init, Tracker::update;

  TrackResult init(const TrackerFrame& frame, const Box& box) override {
    check_frame(frame);
    timings_.clear();
    desc_ = frame.image.desc();
    const Box b = clip_initial_box(box, desc_);
    const ConstImageView host = host_pixels(frame);
    // The reference's centre, x + (w - 1) / 2, is in pixel-index coordinates: 0.5 left of the box's.
    cx_ = b.cx() - 0.5;
    cy_ = b.cy() - 0.5;
    w_ = b.w;
    h_ = b.h;
    const cv::Scalar mean = cv::mean(as_mat(host));
    fill_ = host.desc.channels == 1 ? cv::Scalar(mean[0], mean[0], mean[0]) : mean;
    engine_->set_template(crop(host, kExemplarSize, std::round(template_side())).view());
    misses_ = 0;
    started_ = true;
    last_ = {inside_frame(b), 1.0, TrackState::tracking};
    return last_;
  }

  TrackResult update(const TrackerFrame& frame) override {
    check_frame(frame);
    check_update_desc(frame.image.desc());
    timings_.clear();
    const ConstImageView host = host_pixels(frame);
    const double s_z = template_side(), scale_z = kExemplarSize / s_z;
    const double s_x = s_z * kInstanceSize / kExemplarSize;
    const nano::HeadOutput out = engine_->track(crop(host, kInstanceSize, std::round(s_x)).view());

    // Grid points, in search-crop pixels from the crop's centre (the reference's generate_points):
    // ori = -(16 // 2) * 16 = -128, point (i, j) = (ori + 16 j, ori + 16 i), so -128 .. 112 each way. The
    // grid is half a stride off centre (the 16 x 16 map of a 255 px crop has no middle cell); training
    // used the same points (ori = 127 - 128 in crop coordinates), and OpenCV's TrackerNano the same.
    constexpr double ori = -(kScoreSize / 2) * kStride;
    auto change = [](double r) { return std::max(r, 1 / r); };
    auto side = [](double w, double h) {
      const double pad = (w + h) * 0.5;
      return std::sqrt((w + pad) * (h + pad));
    };
    const double target_side = side(w_ * scale_z, h_ * scale_z), target_ratio = w_ / h_;
    double best_pscore = -1, best_penalty = 0, best_score = 0;
    std::array<double, 4> best_box{};
    for (int i = 0; i < kCells; ++i) {
      const std::size_t u = std::size_t(i);
      // Softmax over the two logits, channel 1 the target.
      const double score = 1 / (1 + std::exp(double(out.cls[u]) - double(out.cls[u + kCells])));
      const double px = ori + kStride * (i % kScoreSize), py = ori + kStride * (i / kScoreSize);
      const double x1 = px - out.loc[u], y1 = py - out.loc[u + kCells];
      const double x2 = px + out.loc[u + 2 * kCells], y2 = py + out.loc[u + 3 * kCells];
      const double w = x2 - x1, h = y2 - y1;
      const double s_c = change(side(w, h) / target_side), r_c = change(target_ratio / (w / h));
      const double penalty = std::exp(-(r_c * s_c - 1) * params_.penalty_k);
      const double pscore = penalty * score * (1 - params_.window_influence) + window_[u] * params_.window_influence;
      if (pscore > best_pscore) {  // the first of equals, as np.argmax
        best_pscore = pscore;
        best_penalty = penalty;
        best_score = score;
        best_box = {(x1 + x2) / 2, (y1 + y2) / 2, w, h};
      }
    }
    const double rate = best_penalty * best_score * params_.size_rate;
    const double cx = cx_ + best_box[0] / scale_z, cy = cy_ + best_box[1] / scale_z;
    const double w = w_ * (1 - rate) + best_box[2] / scale_z * rate, h = h_ * (1 - rate) + best_box[3] / scale_z * rate;
    // The reference's _bbox_clip: centre in the frame, size between min_size and the frame.
    cx_ = std::clamp(cx, 0.0, double(desc_.width));
    cy_ = std::clamp(cy, 0.0, double(desc_.height));
    w_ = std::clamp(w, params_.min_size, std::max(params_.min_size, double(desc_.width)));
    h_ = std::clamp(h, params_.min_size, std::max(params_.min_size, double(desc_.height)));

    last_.score = best_score;
    if (best_score >= params_.min_score) {
      misses_ = 0;
      last_.state = TrackState::tracking;
    } else {
      last_.state = ++misses_ > params_.max_predicted ? TrackState::lost : TrackState::predicted;
    }
    last_.box = inside_frame({cx_ + 0.5 - w_ / 2, cy_ + 0.5 - h_ / 2, w_, h_});
    return last_;
  }

  std::vector<DispatchTiming> last_timings() const override { return timings_; }
  bool uses_host_pixels() const override { return true; }  // the crops are cut on the host
  std::string describe() const override { return "nano (" + engine_->describe() + ")"; }

 protected:
  // The nano tracker reads only the host pixels, which Tracker::init/update pass along: the device image
  // is made for the frame's desc (the interface hands frames over on it) but nothing is uploaded.
  const DeviceImage& upload_host_frame(ConstImageView frame, bool starting) override {
    if (!starting) check_update_desc(frame.desc);
    if (!image_ || !(image_->desc() == frame.desc)) image_ = device_.create_image(frame.desc);
    return *image_;
  }

 private:
  void check_update_desc(const ImageDesc& desc) const {
    if (!started_) throw Error(ErrorKind::invalid_argument, "the tracker was not started (init) before update");
    if (!(desc == desc_))
      throw Error(ErrorKind::invalid_argument, "frame is " + to_string(desc) + " but the tracker started on " + to_string(desc_));
  }

  double template_side() const {
    const double pad = params_.context * (w_ + h_);
    return std::sqrt((w_ + pad) * (h_ + pad));
  }

  // The frame's host pixels; downloaded (one submission) when the caller had none.
  ConstImageView host_pixels(const TrackerFrame& frame) {
    if (frame.host.data != nullptr) return frame.host;
    if (!(downloaded_.desc == frame.image.desc())) downloaded_ = HostImage(frame.image.desc());
    device_.download(*stream_, frame.image, downloaded_.view());
    stream_->finish();
    const std::vector<DispatchTiming> t = stream_->timings();
    timings_.insert(timings_.end(), t.begin(), t.end());
    return downloaded_.view();
  }

  static cv::Mat as_mat(ConstImageView v) {
    return cv::Mat(v.desc.height, v.desc.width, CV_8UC(v.desc.channels), const_cast<std::uint8_t*>(v.data), v.stride_bytes);
  }

  // pysot's get_subwindow: the side x side pixels from floor(c - (side + 1) / 2 + 0.5), mean-colour
  // padding outside the frame, resized (bilinear, cv2.resize's sample positions) to size x size B,G,R.
  HostImage crop(ConstImageView frame, int size, double side) {
    side = std::max(side, 1.0);
    const double c = (side + 1) / 2;
    const double x0 = std::floor(cx_ - c + 0.5), y0 = std::floor(cy_ - c + 0.5);
    const double step = side / size;
    const cv::Matx23d map(step, 0, x0 + 0.5 * step - 0.5, 0, step, y0 + 0.5 * step - 0.5);
    HostImage out(ImageDesc{size, size, 3, PixelFormat::u8});
    cv::Mat dst(size, size, CV_8UC3, out.bytes.data());
    const cv::Mat src = as_mat(frame);
    if (frame.desc.channels == 3) {
      cv::warpAffine(src, dst, map, dst.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, fill_);
    } else {
      cv::warpAffine(src, grey_, map, dst.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, fill_);
      cv::cvtColor(grey_, dst, cv::COLOR_GRAY2BGR);
    }
    return out;
  }

  Box inside_frame(const Box& b) const {
    const double x0 = std::clamp(b.x, 0.0, desc_.width - 1.0), y0 = std::clamp(b.y, 0.0, desc_.height - 1.0);
    const double x1 = std::clamp(b.x + b.w, x0 + 1, double(desc_.width)), y1 = std::clamp(b.y + b.h, y0 + 1, double(desc_.height));
    return {x0, y0, x1 - x0, y1 - y0};
  }

  Device& device_;
  NanoParams params_;
  std::unique_ptr<nano::Engine> engine_;
  std::array<double, kCells> window_{};
  std::unique_ptr<Stream> stream_;
  std::unique_ptr<DeviceImage> image_;
  ImageDesc desc_{0, 0, 0, PixelFormat::u8};
  HostImage downloaded_;
  cv::Mat grey_;
  cv::Scalar fill_;
  double cx_ = 0, cy_ = 0, w_ = 0, h_ = 0;  // the reference's state: centre (pixel-index coordinates), size
  int misses_ = 0;
  bool started_ = false;
  TrackResult last_;
  std::vector<DispatchTiming> timings_;
};

}  // namespace

std::unique_ptr<Tracker> make_nano_tracker(Device& device, const NanoParams& params) {
  return std::make_unique<NanoTracker>(device, params);
}

}  // namespace aquavis
