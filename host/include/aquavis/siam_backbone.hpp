// Trained weights for the Siamese tracker: a backbone in an ONNX file, run by OpenCV's DNN module in
// place of the hand-made features. The correlation and the head stay on aquavis's kernels.
//
// The model takes one crop as B,G,R (or grey) floats in 0..255, NCHW 1 x channels x S x S, and returns
// one feature map 1 x C x s x s; any normalisation the weights need belongs inside the model. The
// tracker feeds it exemplar crops of exemplar_cells * 8 samples and search crops of search_cells * 8
// (128 and 256 by default; SiamRPN's AlexNet was trained on 127 and 255).
#pragma once
#include <filesystem>
#include <memory>
#include <vector>

#include "aquavis/image.hpp"
#include "aquavis/reference/siam_features.hpp"

namespace aquavis {

struct FeatureMaps {
  int channels = 0, height = 0, width = 0;
  std::vector<float> values;  // [channel][y][x]
};

class OnnxBackbone {
 public:
  // Throws Error(io) when the file is missing or unreadable, Error(invalid_argument) when it is not an
  // ONNX model OpenCV can run.
  explicit OnnxBackbone(const std::filesystem::path& model);
  ~OnnxBackbone();
  OnnxBackbone(OnnxBackbone&&) noexcept;
  OnnxBackbone& operator=(OnnxBackbone&&) noexcept;

  // The maps of a crop (8-bit, 1 or 3 channels). Throws Error(invalid_argument) naming the model when
  // it fails on this input or does not return one 4-D map.
  FeatureMaps features(ConstImageView crop);
  const std::filesystem::path& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The S x S samples of `crop` as pixels (bilinear, `fill` outside the frame), for the backbone: the same
// sample positions as reference::siam::crop_features, through cv::warpAffine.
HostImage crop_pixels(ConstImageView frame, const reference::siam::CropWindow& crop, reference::siam::FillColour fill, int samples);

}  // namespace aquavis
