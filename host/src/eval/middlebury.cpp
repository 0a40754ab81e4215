#include "aquavis/middlebury.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "aquavis/error.hpp"
#include "../io/image_decode.hpp"

namespace fs = std::filesystem;

namespace aquavis::middlebury {
namespace {

// The files of one layout: left, right, left ground truth, the right view's ground truth (optional),
// the stored value per pixel of disparity, and the collection's name.
struct Layout {
  const char* left;
  const char* right;
  const char* truth;
  const char* right_truth;
  double scale;
  const char* collection;
};

HostImage to_host(const cv::Mat& m) {
  HostImage out(ImageDesc{m.cols, m.rows, m.channels(), PixelFormat::u8});
  for (int y = 0; y < m.rows; ++y) std::memcpy(out.view().row(y), m.ptr(y), out.desc.row_bytes());
  return out;
}

cv::Mat read_image(const fs::path& path, int flags) {
  cv::Mat m = io::decode_image_file(path, flags);
  if (m.empty()) throw Error(ErrorKind::io, "stereo scene: cannot read " + path.string());
  return m;
}

// Ground truth in px (0 = unknown) from a stored 8- or 16-bit map.
std::vector<float> read_truth(const fs::path& path, double scale, int w, int h) {
  const cv::Mat raw = read_image(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (raw.cols != w || raw.rows != h)
    throw Error(ErrorKind::io, "stereo scene: " + path.string() + " is " + std::to_string(raw.cols) + "x" + std::to_string(raw.rows) +
                                   ", the images are " + std::to_string(w) + "x" + std::to_string(h));
  cv::Mat f;
  raw.convertTo(f, CV_32F, 1.0 / scale);
  std::vector<float> out(std::size_t(w) * std::size_t(h));
  for (int y = 0; y < h; ++y) std::memcpy(&out[std::size_t(y) * std::size_t(w)], f.ptr<float>(y), std::size_t(w) * sizeof(float));
  return out;
}

std::vector<std::uint8_t> read_mask(const fs::path& path, int w, int h) {
  const cv::Mat m = read_image(path, cv::IMREAD_GRAYSCALE);
  if (m.cols != w || m.rows != h) throw Error(ErrorKind::io, "stereo scene: " + path.string() + " does not match the images' size");
  std::vector<std::uint8_t> out(std::size_t(w) * std::size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) out[std::size_t(y) * std::size_t(w) + std::size_t(x)] = m.at<std::uint8_t>(y, x) == 255 ? 1 : 0;
  return out;
}

// The 2014 scenes' file names start with the scene's name: Adirondack_left.png.
bool find_2014(const fs::path& root, Layout& layout, std::string& left, std::string& right, std::string& truth) {
  const std::string stem = root.filename().string();
  left = stem + "_left.png", right = stem + "_right.png", truth = stem + "_gt.png";
  if (!fs::exists(root / left) || !fs::exists(root / right) || !fs::exists(root / truth)) return false;
  layout = {left.c_str(), right.c_str(), truth.c_str(), nullptr, 1.0, "2014"};
  return true;
}

}  // namespace

int Scene::num_disparities() const { return std::max(16, int(std::ceil(max_truth / 16.0f)) * 16); }

Scene open_scene(const fs::path& root) {
  if (!fs::is_directory(root)) throw Error(ErrorKind::io, "stereo scene: no folder " + root.string());
  static const Layout layouts[] = {
      {"imL.png", "imR.png", "groundtruth.png", nullptr, 0, "v2"},  // scale from info.txt
      {"scene1.row3.col3.ppm", "scene1.row3.col4.ppm", "truedisp.row3.col3.pgm", nullptr, 16, "2001"},
      {"im2.ppm", "im6.ppm", "disp2.pgm", "disp6.pgm", 8, "2001"},
      {"im0.pgm", "im1.pgm", "disp0.pgm", "disp1.pgm", 8, "2001"},
      // 2005 at full size stores disparity x 1, at third size (2006 here) x 3: told apart by dmin.txt,
      // which only the full-size sets carry.
      {"view1.png", "view5.png", "disp1.png", "disp5.png", 1, "2005"},
      {"view1.png", "view5.png", "disp1.png", "disp5.png", 3, "2006"},
  };
  Layout layout{};
  std::string names[3];
  bool found = false;
  for (const Layout& l : layouts) {
    if (!fs::exists(root / l.left) || !fs::exists(root / l.right) || !fs::exists(root / l.truth)) continue;
    const bool full_size = fs::exists(root / "dmin.txt");
    if (std::string(l.collection) == "2005" && !full_size) continue;
    layout = l;
    found = true;
    break;
  }
  if (!found && !find_2014(root, layout, names[0], names[1], names[2]))
    throw Error(ErrorKind::io, "stereo scene " + root.string() +
                                   ": no known layout (im2/im6/disp2, imL/imR/groundtruth, view1/view5/disp1, NAME_left/_right/_gt, ...)");
  Scene scene;
  scene.root = root;
  scene.name = std::string(layout.collection) + "/" + root.filename().string();
  scene.left = to_host(read_image(root / layout.left, cv::IMREAD_COLOR));
  scene.right = to_host(read_image(root / layout.right, cv::IMREAD_COLOR));
  const int w = scene.left.desc.width, h = scene.left.desc.height;
  if (!(scene.right.desc == scene.left.desc))
    throw Error(ErrorKind::io, "stereo scene " + root.string() + ": left and right images differ in size");
  double scale = layout.scale;
  if (scale == 0) {  // v2: info.txt holds the scale, then the largest disparity
    std::ifstream info(root / "info.txt");
    double max_disparity = 0;
    if (!(info >> scale >> max_disparity) || scale <= 0)
      throw Error(ErrorKind::io, "stereo scene " + root.string() + ": info.txt must hold the ground truth's scale and largest disparity");
    scene.max_truth = float(max_disparity);
  }
  scene.truth = read_truth(root / layout.truth, scale, w, h);
  for (float t : scene.truth) scene.max_truth = std::max(scene.max_truth, t);
  if (fs::exists(root / "nonocc.png")) {
    scene.nonocc = read_mask(root / "nonocc.png", w, h);
    scene.masked = true;
  } else if (layout.right_truth && fs::exists(root / layout.right_truth)) {
    const std::vector<float> right = read_truth(root / layout.right_truth, scale, w, h);
    scene.nonocc.assign(scene.truth.size(), 0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
        const float d = scene.truth[i];
        const int xr = int(std::lround(float(x) - d));
        if (d <= 0 || xr < 0) continue;
        const float dr = right[std::size_t(y) * std::size_t(w) + std::size_t(xr)];
        scene.nonocc[i] = dr > 0 && std::fabs(dr - d) <= 1.0f ? 1 : 0;
      }
  } else {
    scene.nonocc.resize(scene.truth.size());
    for (std::size_t i = 0; i < scene.truth.size(); ++i) scene.nonocc[i] = scene.truth[i] > 0 ? 1 : 0;
  }
  return scene;
}

SceneScores score(const Scene& scene, ConstImageView disparity16) {
  check_view(disparity16, "disparity");
  const int w = scene.left.desc.width, h = scene.left.desc.height;
  if (disparity16.desc.width != w || disparity16.desc.height != h || disparity16.desc.channels != 1 ||
      disparity16.desc.format != PixelFormat::s16)
    throw Error(ErrorKind::invalid_argument, "scoring " + scene.name + " needs a " + std::to_string(w) + "x" + std::to_string(h) +
                                                 " s16 disparity, got " + to_string(disparity16.desc));
  SceneScores s;
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const std::int16_t*>(disparity16.row(y));
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
      const float t = scene.truth[i];
      if (t <= 0) continue;
      const bool has = row[x] >= 0;
      const float err = has ? std::fabs(float(row[x]) / 16.0f - t) : 0.0f;
      for (Scores* sc : {&s.all, scene.nonocc[i] ? &s.nonocc : nullptr}) {
        if (!sc) continue;
        ++sc->pixels;
        sc->valid += has;
        for (int k = 0; k < 3; ++k) sc->bad[k] += !has || err > float(kBadThresholds[k]);
      }
    }
  }
  return s;
}

}  // namespace aquavis::middlebury
