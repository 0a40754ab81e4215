// The host half of the Siamese tracker: turning template maps into correlation kernels, and
// correlation responses into a box (SiamRPN's anchors, penalties, cosine window, smoothing and NMS).
// Plain math on small arrays, independent of the device, so that tests can drive it directly.
//
// Without trained weights the kernels are made from the maps themselves. For anchor a with template
// maps T and background maps B (mean of the maps around the target):
//   classification (2k): T and B; the class score of a location with search maps x is
//     rho = (<x, T> - <x, B> - (<B, T> - <B, B>)) / |T - B|^2    (1: like T, 0: like B);
//   regression (4k): dT/dx, dT/dy, (u - c) dT/dx, (v - c) dT/dy (central differences over cells). A
//     first-order expansion x = T(u - d) gives the shift d = (<T, G> - <x, G>) / |G|^2 for G = dT/dx,
//     and likewise dy and the relative size changes: a Lucas-Kanade step computed by correlation.
#pragma once
#include <vector>

#include "aquavis/box.hpp"
#include "aquavis/siam_params.hpp"

namespace aquavis::siam {

struct AnchorKernels {
  int anchors = 0, channels = 0, cells = 0;
  std::vector<float> classification;  // [2k][channels][cells][cells]: T_a, B_a per anchor
  std::vector<float> regression;      // [4k][channels][cells][cells]: dx, dy, sx, sy per anchor
  std::vector<double> class_offset, class_scale;  // per anchor: <B,T> - <B,B> and |T - B|^2
  std::vector<double> reg_offset, reg_scale;      // per anchor and kernel: <T,G> and |G|^2
};

// `templates` [k][channels][cells][cells]; `backgrounds` the same shape; `masks` [k][cells][cells] the
// share of each cell inside the anchor's target box. Every kernel is masked: the exemplar's context is
// mostly background, and unmasked it out-votes the target (measured: on OTB Crossing, a 17 x 50
// pedestrian in a 65 px exemplar, the unmasked tracker stayed on the road, AUC 0.04).
AnchorKernels make_kernels(const std::vector<float>& templates, const std::vector<float>& backgrounds,
                           const std::vector<float>& masks, int anchors, int channels, int cells);

// The share of each of the cells x cells cells inside a centred w x h rectangle (in cells).
std::vector<float> box_mask(double w, double h, int cells);

// The anchor shapes (w, h) at the area of `size` with the params' width/height ratios.
std::vector<Box> anchor_shapes(const Box& size, const std::vector<double>& ratios);

// The search of one frame: the crop's centre and its sample spacing in frame pixels.
struct SearchWindow {
  double cx = 0, cy = 0;  // box-coordinate centre of the search crop
  double step = 1;        // frame pixels per crop sample
};

struct Proposal {
  Box box;
  double score = 0;      // rho: the class score
  double penalised = 0;  // after the change penalty and the cosine window
  double penalty = 1;
  int anchor = 0;
};

struct Selection {
  Proposal best;
  double distractor = 0;  // the best score among proposals that NMS kept apart from the best (0: none)
  int kept = 0;           // proposals NMS kept
};

// `classification` [2k][R][R] and `regression` [4k][R][R] as the correlations gave them; `stride` crop
// samples between neighbouring response locations; `current` the target's box before this frame.
Selection select_proposal(const std::vector<float>& classification, const std::vector<float>& regression,
                          const AnchorKernels& kernels, int response, double stride, const SearchWindow& window, const Box& current,
                          const SiamParams& params);

// SiamRPN's size measure: sqrt((w + p)(h + p)), p = context (w + h).
double context_side(double w, double h, double context);

}  // namespace aquavis::siam
