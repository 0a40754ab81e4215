// The frames every stage runs on: the built-in synthetic underwater scene (host/src/scene), rendered once
// per size and shared by the stages. Rendering is the slow part (~0.4 s a 1920x1080 frame on one core),
// so frames are made in parallel and kept for the run (~450 MB for the four default sizes).
#pragma once
#include <cstddef>
#include <map>
#include <tuple>
#include <vector>

#include <opencv2/core.hpp>

#include "aquavis/box.hpp"

namespace aquavis::bench {

class SceneFrames {
 public:
  // 32 consecutive frames, B,G,R (channels 3) or grey (1): enough for a background model to keep matching,
  // replacing and sorting its components, and, played forwards then backwards, for a smooth track.
  static constexpr int kCount = 32;
  const std::vector<cv::Mat>& get(int width, int height, int channels);
  static Box target_box(int width, int height, int index);  // the fish's true box in frame `index`
  // The index of the t-th frame played forwards then backwards (0..n-1, n-1..0, ...): the fish swims back
  // and forth with no jump, so a tracker keeps its target.
  static std::size_t ping_pong(std::size_t t, std::size_t n) {
    const std::size_t k = t % (2 * n);
    return k < n ? k : 2 * n - 1 - k;
  }

 private:
  std::map<std::tuple<int, int, int>, std::vector<cv::Mat>> frames_;
};

}  // namespace aquavis::bench
