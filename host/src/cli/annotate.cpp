#include "annotate.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace aquavis::cli {
namespace {

cv::Rect to_rect(const Box& b) {
  return {int(std::lround(b.x)), int(std::lround(b.y)), int(std::lround(b.w)), int(std::lround(b.h))};
}

cv::Scalar state_colour(TrackState s) {
  switch (s) {
    case TrackState::tracking: return {0, 220, 0};
    case TrackState::predicted: return {0, 165, 255};
    case TrackState::lost: return {0, 0, 255};
  }
  return {255, 255, 255};
}

// Text with a dark outline, readable on any background.
void label(cv::Mat& img, const std::string& text, cv::Point at, double scale, const cv::Scalar& colour) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

}  // namespace

HostImage annotate(const HostImage& frame, const PipelineFrame& r, int frame_number) {
  const cv::Mat src(frame.desc.height, frame.desc.width, CV_8UC(frame.desc.channels), const_cast<std::uint8_t*>(frame.bytes.data()));
  cv::Mat img;
  if (frame.desc.channels == 1)
    cv::cvtColor(src, img, cv::COLOR_GRAY2BGR);
  else
    img = src.clone();
  for (const auto& reg : r.regions) cv::rectangle(img, to_rect(reg.box), {0, 230, 230}, 1);
  const cv::Point centre(img.cols / 2, img.rows / 2);
  cv::drawMarker(img, centre, {255, 255, 255}, cv::MARKER_CROSS, std::max(6, img.cols / 40), 1);
  if (r.track) cv::rectangle(img, to_rect(r.track->box), state_colour(r.track->state), 2);

  const double scale = std::max(0.35, img.cols / 800.0);
  const int line = int(std::lround(22 * scale / 0.5));
  char text[160];
  std::snprintf(text, sizeof text, "#%d  t %.2f s  %s", frame_number, r.t, r.mode == PipelineMode::detect ? "DETECT" : "TRACK");
  std::string first = text;
  if (r.track) {
    std::snprintf(text, sizeof text, "  %s %.2f", std::string(to_string(r.track->state)).c_str(), r.track->score);
    first += text;
  }
  label(img, first, {4, line}, scale, r.track ? state_colour(r.track->state) : cv::Scalar(0, 230, 230));
  if (r.guidance) {
    std::snprintf(text, sizeof text, "%s  offset %+.2f,%+.2f  size %.2f", std::string(to_string(r.guidance->command)).c_str(),
                  r.guidance->offset_x, r.guidance->offset_y, r.guidance->size_ratio);
    label(img, text, {4, 2 * line}, scale, {255, 255, 255});
  }
  if (r.stereo) {  // a stereo source's matched frame: the target's range and the altitude (the rig's units)
    std::string depth;
    if (r.track_range) {
      std::snprintf(text, sizeof text, "range %.2f  ", r.track_range->median);
      depth += text;
    }
    if (r.altitude) {
      std::snprintf(text, sizeof text, "altitude %.2f", r.altitude->median);
      depth += text;
    }
    if (!depth.empty()) label(img, depth, {4, 3 * line}, scale, {255, 255, 255});
  }
  HostImage out(ImageDesc{img.cols, img.rows, 3, PixelFormat::u8});
  for (int y = 0; y < img.rows; ++y)
    std::copy_n(img.ptr<std::uint8_t>(y), out.desc.row_bytes(), out.bytes.data() + out.desc.row_bytes() * std::size_t(y));
  return out;
}

}  // namespace aquavis::cli
