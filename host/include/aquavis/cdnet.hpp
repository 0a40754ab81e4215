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

struct Frame {
  std::filesystem::path input;        // input/in000123.jpg
  std::filesystem::path groundtruth;  // groundtruth/gt000123.png; empty when the frame is not scored
  int number = 0;                     // the digits of the file name (CDnet numbers frames from 1, SBI from 0)
  bool scored = false;                // number inside temporalROI.txt
};

struct Sequence {
  std::filesystem::path root;
  std::string name;           // the folder's name
  std::vector<Frame> frames;  // in name order, up to the last scored frame (the rest is never read)
  HostImage roi;              // ROI.bmp as one channel (255 = scored); all 255 when the folder has none
  // temporalROI.txt: the first and last scored frame numbers, inclusive. Frames before the first are the
  // model's warm-up; without the file every frame that has ground truth is scored.
  int first_scored = 0, last_scored = 0;
  int scored_frames() const;
};

// Reads the layout: input/ (frames whose names end in a frame number), groundtruth/ (gtNNNNNN.png for
// every scored frame), ROI.bmp and temporalROI.txt (both optional). Throws Error(io) naming the missing or
// malformed part.
Sequence open_sequence(const std::filesystem::path& root);

struct Counts {
  std::uint64_t tp = 0, fp = 0, fn = 0, tn = 0;
  void add(ConstImageView mask, ConstImageView groundtruth, ConstImageView roi);  // mask: 255 = foreground
  Counts& operator+=(const Counts& o);
  double recall() const;
  double precision() const;
  double f_measure() const;
  double pwc() const;  // 100 (FP + FN) / (TP + FP + FN + TN)
};

// CDnet's category and overall scores: the mean of the per-sequence measures (each sequence weighs the
// same however many frames it has), not the measures of summed counts.
struct MeanScores {
  int sequences = 0;
  double recall = 0, precision = 0, f_measure = 0, pwc = 0;
};
MeanScores mean_scores(const std::vector<Counts>& per_sequence);

}  // namespace aquavis::cdnet
