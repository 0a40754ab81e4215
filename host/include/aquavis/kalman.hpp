// Kalman prediction of a target's centre, so that the tracker searches where the target is going: the
// constant-acceleration model of the amphibious-robot paper (equation 10: x, y, vx, vy, ax, ay), the
// constant-velocity model of the earlier prototype (x, y, vx, vy), or that CV model beside a "holding
// still" model, mixed as interacting multiple models (the default); time in frames (dt = 1).
#pragma once
#include <memory>

#include "aquavis/fct_params.hpp"

namespace aquavis {

struct Point2 {
  double x = 0, y = 0;
};

class KalmanPredictor {
 public:
  // `process_noise` q is the spectral density of the white noise driving the highest derivative
  // (acceleration for CV, jerk for CA); `measurement_noise` r the variance of a measured position (px^2).
  // KalmanModel::off predicts the last position. `still_step_rate` (imm only; 0: off): the still model's
  // step variance becomes the larger of r and an exponential mean, with this weight for the newest, of
  // half the squared step between measurements. A target that jitters by more than r from frame to frame
  // (a low frame rate) is then still explained by holding still rather than by a velocity.
  // `innovation_gate` (0: off): predict() returns the last measured position, not the filter's prediction,
  // unless the moving model's normalised innovation (squared, chi-square with 2 degrees of freedom when
  // the model fits) was at most the gate on the last measurement and on average (exponential mean,
  // weight 0.3) over the recent ones, and at least 3 measurements came since reset(): the velocity is
  // used only while it explains the motion. The filter itself runs on unchanged.
  KalmanPredictor(KalmanModel model, double process_noise, double measurement_noise, double still_step_rate = 0,
                  double innovation_gate = 0);
  ~KalmanPredictor();
  KalmanPredictor(KalmanPredictor&&) noexcept;
  KalmanPredictor& operator=(KalmanPredictor&&) noexcept;

  void reset(Point2 position);  // at rest, with a wide prior on velocity (and acceleration)
  Point2 predict();             // advances one frame; returns the predicted position
  void correct(Point2 measured);
  Point2 position() const;      // the current estimate
  Point2 velocity() const;      // px / frame (0 with KalmanModel::off)
  bool gate_open() const;       // innovation_gate: whether predict() uses the velocity now (true without a gate)

 private:
  struct State;
  std::unique_ptr<State> s_;
};

}  // namespace aquavis
