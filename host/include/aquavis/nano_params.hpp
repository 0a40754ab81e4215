// Parameters of the nano tracker: NanoTrack v2 (HonglinChu/SiamTrackers; a MobileNetV3 backbone and an
// anchor-free, SiamBAN-style head with a pixel-wise correlation), trained weights run by OpenCV DNN on
// the host CPU or by aquavis's own kernels on the tracker's device, with the model's published tracking
// procedure (docs/nano.md). The defaults are the model's own (configv2.yaml, TRACK), not tuned here.
#pragma once
#include <string>

namespace aquavis {

// Who runs the networks. automatic: aquavis's kernels on the tracker's device, any backend (on the CPU
// backend too since they overtook OpenCV DNN there, docs/nano.md); opencv: OpenCV DNN on the host CPU.
enum class NanoEngine { automatic, opencv, aquavis };

struct NanoParams {
  double context = 0.5;            // template side s_z = sqrt((w + c (w + h)) (h + c (w + h))), c = context
  double window_influence = 0.49;  // cosine window's weight against the penalised score
  double penalty_k = 0.15;         // scale/aspect change penalty exp(-(r_c s_c - 1) k)
  double size_rate = 0.385;        // size smoothing: rate = penalty x score x size_rate of the new size is taken
  double min_size = 10;            // the box's width and height stay at least this (px), as the reference
  // States, as siam's: below min_score a frame is PREDICTED, after max_predicted of them in a row LOST.
  // The box follows the best grid point on every frame either way (the reference procedure has no
  // coasting), so a target seen again is picked up without a restart.
  double min_score = 0.2;
  int max_predicted = 10;  // the command line and the pipeline set it from track.state.max_predicted
  // A folder holding nanotrack_backbone*.onnx and nanotrack_head*.onnx; empty: the shipped model.
  std::string model;
  NanoEngine engine = NanoEngine::automatic;

  bool operator==(const NanoParams&) const = default;
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const NanoParams& params);

}  // namespace aquavis
