// CDnet 2014 sequences and their scoring (Goyal, Jodoin, Porikli, Konrad, Ishwar; changedetection.net):
// only frames inside temporalROI.txt, only pixels with ROI 255 and ground truth not 85 or 170;
// ground truth 255 is positive, 0 and 50 are negative.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "aquavis/image.hpp"

namespace aquavis::cdnet {

struct Sequence {
  std::filesystem::path root;
  std::vector<std::filesystem::path> inputs;        // input/in000001.jpg ... in name order
  std::vector<std::filesystem::path> groundtruth;   // groundtruth/gt000001.png ...
  HostImage roi;                                    // ROI.bmp as one channel (255 = scored)
  int first_scored = 1, last_scored = 0;            // temporalROI.txt, 1-based, inclusive
};

// Throws Error(io) naming the missing or malformed part.
Sequence open_sequence(const std::filesystem::path& root);

struct Counts {
  std::uint64_t tp = 0, fp = 0, fn = 0, tn = 0;
  void add(ConstImageView mask, ConstImageView groundtruth, ConstImageView roi);  // mask: 255 = foreground
  double recall() const;
  double precision() const;
  double f_measure() const;
  double pwc() const;  // 100 (FP + FN) / (TP + FP + FN + TN)
};

}  // namespace aquavis::cdnet
