#include "run_outputs.hpp"

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "annotate.hpp"
#include "aquavis/error.hpp"
#include "json_text.hpp"
#include "run_json.hpp"
#include "stop_signals.hpp"

namespace aquavis::cli {
namespace {

std::string png_name(const std::string& frame_name) { return std::filesystem::path(frame_name).stem().string() + ".png"; }

// A video file keeps one frame size: after a size change the annotated frames are scaled to the first size.
HostImage fit(const HostImage& img, const ImageDesc& size) {
  if (img.desc == size) return img;
  const cv::Mat src(img.desc.height, img.desc.width, CV_8UC3, const_cast<std::uint8_t*>(img.bytes.data()));
  HostImage out(size);
  cv::Mat dst(size.height, size.width, CV_8UC3, out.bytes.data());
  cv::resize(src, dst, dst.size(), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace

RunOutputs::RunOutputs(const RunOutputPaths& paths, double fps) {
  if (!paths.json.empty()) json_ = LineFile(paths.json, "the JSON lines");
  if (!paths.video.empty()) {
    video_is_file_ = io::is_video_file(paths.video);
    video_ = io::open_sink(paths.video, video_is_file_ ? io::MediaKind::video : io::MediaKind::folder, fps);
  }
  if (!paths.masks.empty()) masks_ = io::open_sink(paths.masks, io::MediaKind::folder, 0);
  if (!paths.enhanced.empty()) enhanced_ = io::open_sink(paths.enhanced, io::MediaKind::folder, 0);
}

RunOutputs::~RunOutputs() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() is called explicitly on the normal paths
  }
}

void RunOutputs::write(int frame_number, const io::Frame& frame, const PipelineFrame& r, const Pipeline& pipeline) {
  const HoldStopSignals whole_files;  // a second Ctrl-C lands once this frame's files are whole
  if (json_.is_open()) json_.write(json_text(frame_json(frame_number, frame.t, r)));
  if (video_) {
    HostImage img = annotate(frame.image, r, frame_number);
    if (video_is_file_) {
      if (!video_size_) video_size_ = img.desc;
      img = fit(img, *video_size_);
    }
    video_->write(io::Frame{std::move(img), png_name(frame.name), frame.index, frame.t});
  }
  if (masks_ && r.detected) {
    const Detection& d = pipeline.last_detection();
    masks_->write(io::Frame{d.scale == 1 ? d.mask : full_frame_mask(d, frame.image.desc), png_name(frame.name), frame.index, frame.t});
  }
  if (enhanced_ && !pipeline.last_enhanced().bytes.empty())
    enhanced_->write(io::Frame{pipeline.last_enhanced(), frame.name, frame.index, frame.t});
}

void RunOutputs::close() {
  for (auto* sink : {video_.get(), masks_.get(), enhanced_.get()})
    if (sink) sink->close();
  json_.close();
}

}  // namespace aquavis::cli
