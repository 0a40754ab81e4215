// Cross-correlation of template feature maps with search feature maps: the heavy operation of Siamese
// trackers, and the specification of the xcorr kernels. Maps are float tensors [count][channels][h][w].
//
// - Depthwise (SiamRPN++): each channel of the template against the same channel of its search map:
//     out[n][c][y][x] = sum_{i < th} sum_{j < tw} t[n][c][i][j] * s[n][c][y + i][x + j]
// - Up-channel (SiamRPN): the template holds `out_channels` kernels of `channels` channels each (the 2k
//   classification or 4k regression kernels), summed over the channels:
//     out[n][o][y][x] = sum_c sum_i sum_j t[n][o * channels + c][i][j] * s[n][c][y + i][x + j]
// out is (sh - th + 1) x (sw - tw + 1). One template may serve every search map (shared_template), or
// each search map n has its own template n: several targets or streams in one dispatch.
// The reference sums in the order written, in float from 0. Kernels may sum in any order: they equal the
// reference bit for bit when the inputs are integer-valued and every partial sum stays below 2^24, and
// are within 1.5e-4 of it relative to the largest |out| otherwise (docs/numerics.md).
#pragma once
#include <vector>

namespace aquavis::reference {

struct TensorShape {
  int count = 1, channels = 1, height = 1, width = 1;
  long long elements() const { return (long long)count * channels * height * width; }
  bool operator==(const TensorShape&) const = default;
};

enum class XCorrMode { depthwise, up_channel };

struct XCorrPlan {
  XCorrMode mode = XCorrMode::depthwise;
  int count = 1;            // search maps (and templates, unless shared_template)
  int channels = 1;         // channels of a search map
  int out_channels = 1;     // up-channel: kernels per template (depthwise: = channels)
  int template_height = 1, template_width = 1;
  int search_height = 1, search_width = 1;
  bool shared_template = false;

  TensorShape template_shape() const;
  TensorShape search_shape() const;
  TensorShape output_shape() const;
};

// Throws Error(invalid_argument) naming the bad field (sizes < 1, a template larger than the search map,
// more than AQV_XCORR_MAX_TEMPLATE cells or AQV_XCORR_MAX_CHANNELS channels).
void validate(const XCorrPlan& plan);

// `templ`, `search` hold template_shape() and search_shape() elements; returns output_shape() elements.
std::vector<float> cross_correlate(const XCorrPlan& plan, const std::vector<float>& templ, const std::vector<float>& search);

}  // namespace aquavis::reference
