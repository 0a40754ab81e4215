#include "fish_wander.hpp"

#include <algorithm>
#include <cmath>

#include "aquavis/error.hpp"

namespace aquavis::scene {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRefWidth = 320.0;

// Speeds (ref px/s) and durations (s). Bursts of 1-2 s at 60-85 px/s (the figure-of-eight's peak is ~80),
// glides of 0.5-2 s in which the speed decays with a 0.35 s time constant: after 0.5 s it is a quarter,
// after 1.5 s under 2 % (below 0.1 px/frame at 15 fps), the hover of a fish between bursts.
constexpr double kBurstSpeedMin = 60.0, kBurstSeconds[2] = {1.0, 2.0}, kGlideSeconds[2] = {0.5, 2.0};
constexpr double kAccelerateSeconds = 0.18, kCoastSeconds = 0.35;
// Turning: a smooth random turn rate (knots every 0.7 s, up to 1.2 rad/s), a turn of up to 1.3 rad in the
// first 0.5 s of each burst (fish often turn as they start a burst), never above 3 rad/s in all.
constexpr double kWanderTurn = 1.2, kKnotSeconds = 0.7, kKickTurn = 1.3, kKickSeconds = 0.5, kMaxTurn = 3.0;
// Fish swim mostly level: the vertical part of the velocity is halved, which keeps the fish in the upper
// and middle water with gentle climbs and dives (and across the horizon at 0.38 H onto the seabed).
constexpr double kVertical = 0.5;
// Where the fish may wander freely (fractions of the frame), and the band beyond it over which it turns
// more and more firmly toward the centre. Measured over seeds 1..200, 60 s each at 320x240: the centre
// stays in x [0.06 W, 0.94 W] and y [0.16 H, 0.76 H], so the fish's box is never clipped.
constexpr double kFreeU[2] = {0.28, 0.72}, kBandU = 0.14;
constexpr double kFreeV[2] = {0.32, 0.54}, kBandV = 0.10;
constexpr double kSteerGain = 4.0;  // rad/s per radian of heading error, when fully in the band

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
double unit(std::uint64_t x) { return double(x >> 11) * 0x1.0p-53; }
double lerp(double a, double b, double f) { return a + (b - a) * f; }
double wrap(double angle) { return std::remainder(angle, 2 * kPi); }  // to [-pi, pi]

}  // namespace

FishWander::FishWander(std::uint32_t seed, int width, int height)
    // Its own stream, apart from the texture hashes, so a seed's seabed is the same with either path.
    : key_(std::uint64_t(seed) * 0xd1342543de82ef95ull ^ 0x6a09e667f3bcc909ull),
      rng_(key_),
      ref_height_(kRefWidth * height / width),
      scale_(width / kRefWidth) {
  state_.u = kRefWidth * lerp(0.3, 0.7, draw());
  state_.v = ref_height_ * lerp(0.33, 0.55, draw());
  state_.heading = 2 * kPi * draw();
  state_.speed = kBurstSpeedMin * draw();  // already swimming: a first glide coasts, a first burst speeds up
  state_.burst = draw() < 0.5;              // the next phase flips it
  state_.kick = state_.kick_end = 0.0;
  next_phase(0.0);
  previous_ = state_;
}

double FishWander::draw() { return unit(splitmix64(rng_)); }

void FishWander::next_phase(double now) {
  state_.burst = !state_.burst;
  if (state_.burst) {
    state_.phase_end = now + lerp(kBurstSeconds[0], kBurstSeconds[1], draw());
    state_.target = lerp(kBurstSpeedMin, kWanderPeakSpeedMax, draw());
    state_.kick = kKickTurn * (2 * draw() - 1) / kKickSeconds;
    state_.kick_end = now + kKickSeconds;
  } else {
    state_.phase_end = now + lerp(kGlideSeconds[0], kGlideSeconds[1], draw());
    state_.target = 0.0;
  }
}

void FishWander::step() {
  const double h = kWanderStepSeconds, now = double(steps_) * h;
  State& s = state_;
  if (now >= s.phase_end) next_phase(now);
  s.speed += (s.target - s.speed) * (1 - std::exp(-h / (s.burst ? kAccelerateSeconds : kCoastSeconds)));
  // The random turn rate: smooth (smoothstep between knots) and a pure function of time.
  const double knot = now / kKnotSeconds, k0 = std::floor(knot), f = knot - k0;
  auto knot_value = [&](double k) {
    std::uint64_t state = key_ ^ (std::uint64_t(k + 1) * 0x9fb21c651e98df25ull);
    return 2 * unit(splitmix64(state)) - 1;
  };
  double turn = kWanderTurn * lerp(knot_value(k0), knot_value(k0 + 1), f * f * (3 - 2 * f));
  if (now < s.kick_end) turn += s.kick;
  // Near the borders, turn toward the centre, the more firmly the further into the band.
  const double W = kRefWidth, H = ref_height_;
  const double out_u = std::max({kFreeU[0] * W - s.u, s.u - kFreeU[1] * W, 0.0}) / (kBandU * W);
  const double out_v = std::max({kFreeV[0] * H - s.v, s.v - kFreeV[1] * H, 0.0}) / (kBandV * H);
  const double near_border = std::min(1.0, std::max(out_u, out_v));
  if (near_border > 0) {
    const double to_centre = std::atan2(0.5 * (kFreeV[0] + kFreeV[1]) * H - s.v, 0.5 * W - s.u);
    const double steer = std::clamp(kSteerGain * wrap(to_centre - s.heading), -kMaxTurn, kMaxTurn);
    turn = lerp(turn, steer, near_border);
  }
  s.heading = wrap(s.heading + std::clamp(turn, -kMaxTurn, kMaxTurn) * h);
  s.u += s.speed * std::cos(s.heading) * h;
  s.v += kVertical * s.speed * std::sin(s.heading) * h;
  ++steps_;
}

FishPosition FishWander::at(double t) {
  const double h = kWanderStepSeconds;
  if (!(t >= 0) || !std::isfinite(t) || t < double(steps_ - 1) * h)
    throw Error(ErrorKind::invalid_argument, "synthetic scene: the wander path is sampled forward from time 0");
  while (double(steps_) * h < t) {
    previous_ = state_;
    step();
  }
  // Between the last two steps (at times (steps_-1) h and steps_ h), linearly.
  const double f = steps_ == 0 ? 1.0 : std::clamp((t - double(steps_ - 1) * h) / h, 0.0, 1.0);
  return {scale_ * lerp(previous_.u, state_.u, f), scale_ * lerp(previous_.v, state_.v, f)};
}

}  // namespace aquavis::scene
