#include "scene_frames.hpp"

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "aquavis/synthetic_scene.hpp"

namespace aquavis::bench {
namespace {

SyntheticScene scene_of(int width, int height) {
  SyntheticSceneParams sp;
  sp.width = width;
  sp.height = height;
  return SyntheticScene(sp);
}

}  // namespace

const std::vector<cv::Mat>& SceneFrames::get(int width, int height, int channels) {
  const auto key = std::make_tuple(width, height, channels);
  if (auto it = frames_.find(key); it != frames_.end()) return it->second;
  std::vector<cv::Mat> frames(kCount);
  if (channels == 1) {
    const auto& colour = get(width, height, 3);
    for (int i = 0; i < kCount; ++i) cv::cvtColor(colour[std::size_t(i)], frames[std::size_t(i)], cv::COLOR_BGR2GRAY);
  } else {
    const SyntheticScene scene = scene_of(width, height);
    cv::parallel_for_(cv::Range(0, kCount), [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i) {
        const HostImage img = scene.frame(i);
        frames[std::size_t(i)] =
            cv::Mat(height, width, CV_8UC3, const_cast<std::uint8_t*>(img.bytes.data()), img.desc.row_bytes()).clone();
      }
    });
  }
  return frames_.emplace(key, std::move(frames)).first->second;
}

Box SceneFrames::target_box(int width, int height, int index) { return scene_of(width, height).target_box(index); }

}  // namespace aquavis::bench
