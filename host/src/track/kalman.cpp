#include "aquavis/kalman.hpp"

#include <Eigen/Dense>

namespace aquavis {

struct KalmanPredictor::State {
  KalmanModel model;
  int n = 0;  // states: 0 (off), 4 or 6
  Eigen::MatrixXd F, Q, H, R, P;
  Eigen::VectorXd x;
  Point2 last;
};

namespace {

// Per axis, the discrete process noise of white noise of density q on the k-th derivative (dt = 1):
// CV (k = 2): [[1/3, 1/2], [1/2, 1]] q;  CA (k = 3): [[1/20, 1/8, 1/6], [1/8, 1/3, 1/2], [1/6, 1/2, 1]] q.
Eigen::MatrixXd axis_noise(int order, double q) {
  Eigen::MatrixXd a(order, order);
  if (order == 2) a << 1.0 / 3, 1.0 / 2, 1.0 / 2, 1.0;
  else a << 1.0 / 20, 1.0 / 8, 1.0 / 6, 1.0 / 8, 1.0 / 3, 1.0 / 2, 1.0 / 6, 1.0 / 2, 1.0;
  return a * q;
}

}  // namespace

KalmanPredictor::KalmanPredictor(KalmanModel model, double q, double r) : s_(std::make_unique<State>()) {
  s_->model = model;
  if (model == KalmanModel::off) return;
  const int order = model == KalmanModel::constant_velocity ? 2 : 3;  // derivatives per axis
  const int n = 2 * order;
  s_->n = n;
  // State order as in the paper: x, y, vx, vy[, ax, ay].
  s_->F = Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i + 2 < n; ++i) s_->F(i, i + 2) = 1.0;            // position += velocity, velocity += acceleration
  if (order == 3) s_->F(0, 4) = s_->F(1, 5) = 0.5;                  // position += acceleration / 2
  const Eigen::MatrixXd a = axis_noise(order, q);
  s_->Q = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) s_->Q(2 * i, 2 * j) = s_->Q(2 * i + 1, 2 * j + 1) = a(i, j);
  s_->H = Eigen::MatrixXd::Zero(2, n);
  s_->H(0, 0) = s_->H(1, 1) = 1.0;  // (the paper's H repeats its second row: a typo)
  s_->R = Eigen::MatrixXd::Identity(2, 2) * r;
  reset({0, 0});
}

KalmanPredictor::~KalmanPredictor() = default;
KalmanPredictor::KalmanPredictor(KalmanPredictor&&) noexcept = default;
KalmanPredictor& KalmanPredictor::operator=(KalmanPredictor&&) noexcept = default;

void KalmanPredictor::reset(Point2 p) {
  s_->last = p;
  if (s_->n == 0) return;
  s_->x = Eigen::VectorXd::Zero(s_->n);
  s_->x(0) = p.x;
  s_->x(1) = p.y;
  // Position as measured; velocity up to ~10 px/frame and acceleration up to ~3 px/frame^2 a priori.
  s_->P = Eigen::MatrixXd::Zero(s_->n, s_->n);
  s_->P(0, 0) = s_->P(1, 1) = s_->R(0, 0);
  s_->P(2, 2) = s_->P(3, 3) = 100.0;
  if (s_->n == 6) s_->P(4, 4) = s_->P(5, 5) = 9.0;
}

Point2 KalmanPredictor::predict() {
  if (s_->n == 0) return s_->last;
  s_->x = s_->F * s_->x;
  s_->P = s_->F * s_->P * s_->F.transpose() + s_->Q;
  return position();
}

void KalmanPredictor::correct(Point2 z) {
  s_->last = z;
  if (s_->n == 0) return;
  const Eigen::Vector2d innovation = Eigen::Vector2d(z.x, z.y) - s_->H * s_->x;
  const Eigen::Matrix2d S = s_->H * s_->P * s_->H.transpose() + s_->R;
  const Eigen::MatrixXd K = s_->P * s_->H.transpose() * S.inverse();
  s_->x += K * innovation;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(s_->n, s_->n);
  s_->P = (I - K * s_->H) * s_->P;
}

Point2 KalmanPredictor::position() const {
  if (s_->n == 0) return s_->last;
  return {s_->x(0), s_->x(1)};
}

Point2 KalmanPredictor::velocity() const {
  if (s_->n == 0) return {0, 0};
  return {s_->x(2), s_->x(3)};
}

}  // namespace aquavis
