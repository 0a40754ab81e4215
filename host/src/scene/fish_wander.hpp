// The synthetic scene's `wander` path: a fish that swims in burst-and-glide, drawn from the scene's seed.
// Many fish swim this way (a few tail beats, then a coast that slows almost to a stop); a tracker's motion
// prediction has to cope with motion that both moves fast and stops, which the smooth figure-of-eight
// never does. The path is integrated from time 0 in fixed steps, so a position is a pure function of
// (seed, frame size, time), whatever was asked before.
#pragma once
#include <cstdint>

namespace aquavis::scene {

struct FishPosition {
  double cx, cy;  // pixels
};

// The numbers the path is drawn with, at a 320-pixel-wide frame (positions and speeds scale with W/320).
inline constexpr double kWanderPeakSpeedMax = 85.0;  // px/s: a burst's speed is drawn in [60, 85]
inline constexpr double kWanderStepSeconds = 1.0 / 240.0;

class FishWander {
 public:
  FishWander(std::uint32_t seed, int width, int height);
  // The fish's centre at path time t (seconds, >= 0). Calls must not go back in time (the walk only goes
  // forward); a fresh FishWander starts again from time 0. Throws Error(invalid_argument) otherwise.
  FishPosition at(double t);

 private:
  struct State {
    double u, v;        // position in a frame 320 wide (ref px)
    double heading;     // radians, 0 = right, pi/2 = down
    double speed;       // ref px/s along the heading
    bool burst;         // in a burst (accelerating to `target`) or gliding (coasting to a stop)
    double phase_end;   // s
    double target;      // ref px/s
    double kick;        // rad/s: the turn a burst starts with, for its first kKickSeconds
    double kick_end;    // s
  };
  void step();
  void next_phase(double now);
  double draw();  // the path's own random stream, in [0, 1)

  std::uint64_t key_, rng_;
  double ref_height_, scale_;
  long long steps_ = 0;  // state_ is at time steps_ * kWanderStepSeconds
  State state_{}, previous_{};
};

}  // namespace aquavis::scene
