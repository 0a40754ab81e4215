// One code path for every model: a bank of Kalman filters over the same state, mixed as in the
// interacting multiple model estimator (Blom & Bar-Shalom 1988). CV and CA are a bank of one (the mixing
// is then the identity and this is the plain Kalman filter); imm is CV beside a "holding still" model.
#include "aquavis/kalman.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace aquavis {

namespace {

// Per axis, the discrete process noise of white noise of density q on the k-th derivative (dt = 1):
// CV (k = 2): [[1/3, 1/2], [1/2, 1]] q;  CA (k = 3): [[1/20, 1/8, 1/6], [1/8, 1/3, 1/2], [1/6, 1/2, 1]] q.
Eigen::MatrixXd axis_noise(int order, double q) {
  Eigen::MatrixXd a(order, order);
  if (order == 2) a << 1.0 / 3, 1.0 / 2, 1.0 / 2, 1.0;
  else a << 1.0 / 20, 1.0 / 8, 1.0 / 6, 1.0 / 8, 1.0 / 3, 1.0 / 2, 1.0 / 6, 1.0 / 2, 1.0;
  return a * q;
}

struct Filter {
  Eigen::MatrixXd F, Q;
  Eigen::VectorXd x;
  Eigen::MatrixXd P;
};

// State order as in the paper: x, y, vx, vy[, ax, ay]; `order` derivatives per axis (2 or 3).
Filter moving_model(int order, double q) {
  const int n = 2 * order;
  Filter f;
  f.F = Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i + 2 < n; ++i) f.F(i, i + 2) = 1.0;  // position += velocity, velocity += acceleration
  if (order == 3) f.F(0, 4) = f.F(1, 5) = 0.5;          // position += acceleration / 2
  const Eigen::MatrixXd a = axis_noise(order, q);
  f.Q = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < order; ++i)
    for (int j = 0; j < order; ++j) f.Q(2 * i, 2 * j) = f.Q(2 * i + 1, 2 * j + 1) = a(i, j);
  return f;
}

// The target holds still, up to a random step of variance `step_variance` (px^2) per frame: the
// velocity is forgotten every frame. In the CV state layout, so that the two models mix. The step's
// variance is the measurement's r (0.25 r / r / 4 r: mean AUC 0.455 / 0.456 / 0.447, shared sequences).
Filter still_model(double step_variance) {
  Filter f;
  f.F = Eigen::MatrixXd::Zero(4, 4);
  f.F(0, 0) = f.F(1, 1) = 1.0;
  f.Q = Eigen::MatrixXd::Zero(4, 4);
  f.Q(0, 0) = f.Q(1, 1) = step_variance;
  f.Q(2, 2) = f.Q(3, 3) = step_variance;  // what the velocity may be when the target starts moving again
  return f;
}

}  // namespace

struct KalmanPredictor::State {
  KalmanModel model;
  int n = 0;  // states: 0 (off), 4 or 6
  std::vector<Filter> filters;
  Eigen::MatrixXd H, R;
  Eigen::MatrixXd transition;  // transition(i, j): probability of going from model i to model j
  Eigen::VectorXd weight;      // probability of each model
  Point2 last;
  double still_step_rate = 0;  // 0: the still model's step variance stays r
  double mean_step = 0;        // exponential mean of half the squared step between measurements (px^2)
  double gate = 0;             // innovation_gate; 0: off
  double mean_nis = 0;         // exponential mean of the moving model's normalised innovation squared
  double last_nis = 0;
  int measured = 0;            // measurements since reset()
  bool open() const { return gate <= 0 || (measured >= 3 && last_nis <= gate && mean_nis <= gate); }

  Eigen::VectorXd blended() const {  // the estimate: the models' states weighted by their probabilities
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    for (std::size_t j = 0; j < filters.size(); ++j) x += weight(Eigen::Index(j)) * filters[j].x;
    return x;
  }
};

KalmanPredictor::KalmanPredictor(KalmanModel model, double q, double r, double still_step_rate, double innovation_gate)
    : s_(std::make_unique<State>()) {
  s_->model = model;
  s_->gate = model == KalmanModel::off ? 0.0 : innovation_gate;
  s_->still_step_rate = model == KalmanModel::interacting ? still_step_rate : 0.0;
  if (model == KalmanModel::off) return;
  if (model == KalmanModel::constant_acceleration) {
    s_->filters = {moving_model(3, q)};
  } else {
    s_->filters = {moving_model(2, q)};
    if (model == KalmanModel::interacting) s_->filters.push_back(still_model(r));
  }
  const std::size_t models = s_->filters.size();
  s_->n = int(s_->filters[0].F.rows());
  s_->H = Eigen::MatrixXd::Zero(2, s_->n);
  s_->H(0, 0) = s_->H(1, 1) = 1.0;  // (the paper's H repeats its second row: a typo)
  s_->R = Eigen::MatrixXd::Identity(2, 2) * r;
  // A target keeps its kind of motion for about ten frames (1 / (1 - 0.9)) before it switches. Not
  // sensitive: 0.8 / 0.9 / 0.95 gave mean AUC 0.455 / 0.456 / 0.454 on the shared sequences (q = 0.01).
  constexpr double stay = 0.9;
  s_->transition = Eigen::MatrixXd::Constant(Eigen::Index(models), Eigen::Index(models), models > 1 ? (1 - stay) / double(models - 1) : 0.0);
  s_->transition.diagonal().setConstant(models > 1 ? stay : 1.0);
  reset({0, 0});
}

KalmanPredictor::~KalmanPredictor() = default;
KalmanPredictor::KalmanPredictor(KalmanPredictor&&) noexcept = default;
KalmanPredictor& KalmanPredictor::operator=(KalmanPredictor&&) noexcept = default;

void KalmanPredictor::reset(Point2 p) {
  s_->last = p;
  s_->mean_step = 0;
  s_->mean_nis = s_->last_nis = 0;
  s_->measured = 0;
  if (s_->n == 0) return;
  if (s_->still_step_rate > 0) s_->filters[1].Q(0, 0) = s_->filters[1].Q(1, 1) = s_->R(0, 0);  // as built
  for (Filter& f : s_->filters) {
    f.x = Eigen::VectorXd::Zero(s_->n);
    f.x(0) = p.x;
    f.x(1) = p.y;
    // Position as measured; velocity up to ~10 px/frame and acceleration up to ~3 px/frame^2 a priori.
    f.P = Eigen::MatrixXd::Zero(s_->n, s_->n);
    f.P(0, 0) = f.P(1, 1) = s_->R(0, 0);
    f.P(2, 2) = f.P(3, 3) = 100.0;
    if (s_->n == 6) f.P(4, 4) = f.P(5, 5) = 9.0;
  }
  s_->weight = Eigen::VectorXd::Constant(Eigen::Index(s_->filters.size()), 1.0 / double(s_->filters.size()));
}

Point2 KalmanPredictor::predict() {
  if (s_->n == 0) return s_->last;
  auto& filters = s_->filters;
  const std::size_t models = filters.size();
  // Mixing: each model starts from the blend of all models' estimates, weighted by mix(i, j), the
  // probability that the target was in model i given that it is now in model j. (One model: itself.)
  const Eigen::VectorXd predicted_weight = s_->transition.transpose() * s_->weight;
  std::vector<Eigen::VectorXd> x0(models);
  std::vector<Eigen::MatrixXd> P0(models);
  for (std::size_t j = 0; j < models; ++j) {
    if (models == 1) {
      x0[j] = filters[j].x;
      P0[j] = filters[j].P;
      break;
    }
    auto mix = [&](std::size_t i) {
      return s_->transition(Eigen::Index(i), Eigen::Index(j)) * s_->weight(Eigen::Index(i)) / predicted_weight(Eigen::Index(j));
    };
    x0[j] = Eigen::VectorXd::Zero(s_->n);
    for (std::size_t i = 0; i < models; ++i) x0[j] += mix(i) * filters[i].x;
    P0[j] = Eigen::MatrixXd::Zero(s_->n, s_->n);
    for (std::size_t i = 0; i < models; ++i) {
      const Eigen::VectorXd d = filters[i].x - x0[j];
      P0[j] += mix(i) * (filters[i].P + d * d.transpose());
    }
  }
  for (std::size_t j = 0; j < models; ++j) {
    Filter& f = filters[j];
    f.x = f.F * x0[j];
    f.P = f.F * P0[j] * f.F.transpose() + f.Q;
  }
  s_->weight = predicted_weight;
  return s_->open() ? position() : s_->last;
}

void KalmanPredictor::correct(Point2 z) {
  if (s_->still_step_rate > 0) {  // the still model is filters[1] (the constructor's order)
    const double dx = z.x - s_->last.x, dy = z.y - s_->last.y;
    s_->mean_step += s_->still_step_rate * (0.5 * (dx * dx + dy * dy) - s_->mean_step);
    Filter& still = s_->filters[1];
    still.Q(0, 0) = still.Q(1, 1) = std::max(s_->R(0, 0), s_->mean_step);
  }
  s_->last = z;
  if (s_->n == 0) return;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(s_->n, s_->n);
  Eigen::VectorXd likelihood(Eigen::Index(s_->filters.size()));
  for (std::size_t j = 0; j < s_->filters.size(); ++j) {
    Filter& f = s_->filters[j];
    const Eigen::Vector2d innovation = Eigen::Vector2d(z.x, z.y) - s_->H * f.x;
    const Eigen::Matrix2d S = s_->H * f.P * s_->H.transpose() + s_->R;
    const Eigen::Matrix2d S_inv = S.inverse();
    const Eigen::MatrixXd K = f.P * s_->H.transpose() * S_inv;
    f.x += K * innovation;
    f.P = (I - K * s_->H) * f.P;
    const double d2 = innovation.dot(S_inv * innovation);
    if (j == 0) {  // the moving model (the constructor's order): is its velocity explaining the motion?
      s_->last_nis = d2;
      s_->mean_nis = s_->measured == 0 ? d2 : s_->mean_nis + 0.3 * (d2 - s_->mean_nis);
      ++s_->measured;
    }
    likelihood(Eigen::Index(j)) = std::exp(-0.5 * d2) / (2 * std::numbers::pi * std::sqrt(S.determinant()));
  }
  const Eigen::VectorXd w = s_->weight.cwiseProduct(likelihood);
  // A measurement that no model explains (likelihoods underflow) keeps the model probabilities.
  if (w.sum() > 1e-300) s_->weight = w / w.sum();
}

Point2 KalmanPredictor::position() const {
  if (s_->n == 0) return s_->last;
  const Eigen::VectorXd x = s_->blended();
  return {x(0), x(1)};
}

bool KalmanPredictor::gate_open() const { return s_->open(); }

Point2 KalmanPredictor::velocity() const {
  if (s_->n == 0) return {0, 0};
  const Eigen::VectorXd x = s_->blended();
  return {x(2), x(3)};
}

}  // namespace aquavis
