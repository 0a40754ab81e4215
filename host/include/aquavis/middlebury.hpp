// Middlebury stereo scenes (Scharstein & Szeliski 2002, 2003; Scharstein & Pal, Hirschmuller &
// Scharstein 2007; Scharstein et al. 2014) as ../shared/data/stereo holds them, and their scoring:
// bad-N = the share of scored pixels whose disparity is off by more than N px or missing.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "aquavis/image.hpp"

namespace aquavis::middlebury {

struct Scene {
  std::filesystem::path root;
  std::string name;              // "<collection>/<folder>", e.g. "2006/Aloe"
  HostImage left, right;         // as stored: grey or B,G,R u8
  std::vector<float> truth;      // left ground truth in px, row-major; 0 = unknown
  // Non-occluded pixels (1): the nonocc.png mask where the scene has one (masked = true), else the pixels
  // whose ground truth the right view's ground truth confirms within 1 px, else every known pixel.
  std::vector<std::uint8_t> nonocc;
  bool masked = false;
  float max_truth = 0;           // the largest known disparity (info.txt's when given)
  // The scene's disparity count: the largest ground truth rounded up to 16 (the anchors' choice).
  int num_disparities() const;
};

// Recognises the layouts of the 2001 (im2/im6/disp2, tsukuba's scene1.row3.col3, map's im0/im1/disp0),
// v2 evaluation (imL/imR/groundtruth/nonocc, info.txt), 2005/2006 (view1/view5/disp1/disp5) and 2014
// (*_left/*_right/*_gt) scenes. Throws Error(io) naming the folder and what is missing.
Scene open_scene(const std::filesystem::path& root);

struct Scores {
  std::int64_t pixels = 0;  // scored pixels
  std::int64_t valid = 0;   // of them, with a disparity
  std::int64_t bad[3] = {}; // off by > 1, > 2, > 4 px or missing
  double bad_percent(int i) const { return pixels ? 100.0 * double(bad[i]) / double(pixels) : 0.0; }
  double density_percent() const { return pixels ? 100.0 * double(valid) / double(pixels) : 0.0; }
};
inline constexpr double kBadThresholds[3] = {1.0, 2.0, 4.0};

struct SceneScores {
  Scores all;     // every pixel with known ground truth
  Scores nonocc;  // Scene::nonocc
  // The anchors' measure (../shared/data/README.md): non-occluded where the scene has a mask, else all.
  const Scores& anchor(const Scene& scene) const { return scene.masked ? nonocc : all; }
};

// `disparity16`: the scene's size, s16 disparity x 16 (negative = none).
SceneScores score(const Scene& scene, ConstImageView disparity16);

}  // namespace aquavis::middlebury
