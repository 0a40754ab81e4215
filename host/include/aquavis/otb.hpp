// Single-object tracking sequences (OTB, VOT) and their scoring as the OTB toolkit does it (Wu, Lim &
// Yang, CVPR 2013 / TPAMI 2015): success (IoU) and precision (centre error) curves.
//
// Boxes here are 0-based (x, y) top-left corners; OTB files are 1-based (MATLAB) and are converted when
// read. VOT's 8-value rows (the corners of a rotated box) become axis-aligned boxes by min/max.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "aquavis/box.hpp"

namespace aquavis::otb {

// groundtruth_rect.txt (x,y,w,h; comma, tab or space separated, with or without a final newline) or
// groundtruth.txt (VOT polygons). NaN rows (and rows of zeros) become nullopt: not scored. Throws
// Error(io) naming the file and line on anything else.
std::vector<std::optional<Box>> read_groundtruth(const std::filesystem::path& file);
// The same from the file's text; `name` names it in the errors.
std::vector<std::optional<Box>> parse_groundtruth(std::string_view text, const std::string& name);

struct Sequence {
  std::string name;
  std::filesystem::path root;                 // frames are read with io::open_source(root)
  std::vector<std::optional<Box>> truth;      // per frame, 0-based
};
// A folder with img/ (or frames directly) and groundtruth_rect.txt or groundtruth.txt.
Sequence open_sequence(const std::filesystem::path& root);

struct Scores {
  int frames = 0;                   // frames scored (the first, the initial box, and unannotated ones are not)
  double success_rate = 0;          // share with IoU > 0.5
  double auc = 0;                   // mean success over IoU thresholds 0, 0.05, ..., 1
  double precision20 = 0;           // share with centre error <= 20 px
  double mean_centre_error = 0;     // over frames with a box (px)
  std::vector<double> success;      // at thresholds 0, 0.05, ..., 1 (21)
  std::vector<double> precision;    // at 0, 1, ..., 50 px (51)
};
// `boxes[i]` is the tracker's box for frame i, nullopt when it reported the target lost (scored as a
// miss, IoU 0 and no centre error).
Scores score(const std::vector<std::optional<Box>>& boxes, const std::vector<std::optional<Box>>& truth);

// The success and precision plots of several trackers side by side, as the OTB toolkit draws them
// (legend: AUC, precision at 20 px), written as one PNG. Throws Error(io) naming the file.
struct Curve {
  std::string label;
  Scores scores;
};
void write_plots(const std::filesystem::path& png, const std::string& title, const std::vector<Curve>& curves);

}  // namespace aquavis::otb
