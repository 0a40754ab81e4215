// Parameters of the SiamRPN-style tracker (Li et al., CVPR 2018) as aquavis runs it without trained
// weights: hand-made feature maps (reference/siam_features.hpp) of an exemplar and a search crop, the
// template's maps turned into 2k classification and 4k regression kernels for the k anchors, the
// up-channel cross-correlation on the device, and SiamRPN's proposal selection on the host.
#pragma once
#include <string>
#include <vector>

#include "aquavis/fct_params.hpp"  // KalmanModel

namespace aquavis {

struct SiamParams {
  int exemplar_cells = 16;  // template maps: 16 x 16 cells of 8 x 8 samples (the 127 px exemplar)
  int search_cells = 32;    // search maps: 32 x 32 cells (the 255 px search), response 17 x 17
  double context = 0.5;     // exemplar side sqrt((w + p)(h + p)) with p = context (w + h), as SiamRPN
  std::vector<double> anchor_ratios = {0.33, 0.5, 1, 2, 3};  // k anchors, width / height, at the target's area
  // Background kernels: the mean of the maps of crops displaced by this share of the exemplar side in
  // the four directions. The class score of a location is <x - background, template - background>
  // over |template - background|^2: 1 where it looks like the target, 0 like its surroundings.
  double background_offset = 0.5;
  // The kernels see the target's box in the exemplar widened by this many cells (the rest is masked).
  // Measured on the five sequences of shared/data (mean success AUC): 0 cells 0.437, 1 0.405, 2 0.478,
  // 4 0.433; without a mask 0.379 (the context out-voted small targets).
  double mask_margin = 2.0;
  double penalty_k = 0.05;        // scale/aspect change penalty exp(-(change - 1) k), SiamRPN's form
  double window_influence = 0.4;  // cosine window's weight against the penalised class score
  double size_rate = 0.3;         // size smoothing: rate x penalty x score of the new size is taken
  double max_shift = 1.0;         // regression: at most this many cells of sub-cell shift...
  double max_scale_step = 0.1;    // ...and this relative size change a frame
  double nms_iou = 0.3;           // proposals overlapping a better one by more are suppressed
  int nms_candidates = 30;        // best penalised proposals that NMS looks at
  // Template refresh: on a confident frame (score >= refresh_score) whose best other proposal scores
  // below distractor_ratio x the best, template = (1 - rate) template + rate new. 0: never.
  double refresh_rate = 0.01;
  // At most every refresh_interval frames, with the decay of that many per-frame refreshes: the 25
  // exemplar crops of a refresh cost ~6x the search crop's features.
  int refresh_interval = 5;
  double refresh_score = 0.5;
  double distractor_ratio = 0.9;
  // States: below min_score a frame is PREDICTED (the box coasts on the motion model, nothing is
  // learnt); after max_predicted of them in a row the target is LOST.
  double min_score = 0.2;
  int max_predicted = 10;
  // As FCT's (the command line and the pipeline set these from track.kalman.*). Mean AUC on the shared
  // sequences (OpenCL): imm 0.504 (0.489 with still_step_rate 0), off 0.479, cv (q = 0.01) 0.438.
  KalmanModel kalman = KalmanModel::interacting;
  double process_noise = 3.0;
  double measurement_noise = 25.0;
  double still_step_rate = 0.1;
  // Trained weights, optional: an ONNX backbone run by OpenCV's DNN module in place of the hand-made
  // features (see docs/siam.md). Empty: hand-made features.
  std::string backbone_onnx;

  bool operator==(const SiamParams&) const = default;
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const SiamParams& params);

}  // namespace aquavis
