// The built-in default input: a deterministic synthetic underwater scene. A sandy seabed and rocks seen
// through water that absorbs red light and scatters blue-green veiling light (haze grows with distance),
// flickering caustics, plants swaying in the surge, and one moving target (a fish) whose true box is known.
// The same (params, frame index) always gives the same pixels, on every machine.
#pragma once
#include <cstdint>
#include <vector>

#include "aquavis/box.hpp"
#include "aquavis/image.hpp"

namespace aquavis {

// How the fish moves. figure_eight: the same smooth loop for every seed (one in 9 s at speed 1).
// wander: a path drawn from the seed, in burst-and-glide as many fish swim (bursts of 1-2 s at up to
// 85 px/s at 320x240, then glides of 0.5-2 s that slow almost to a stop), turning smoothly and away from
// the borders; for testing motion prediction on motion that both moves and stops.
enum class FishPath { figure_eight, wander };

struct SyntheticSceneParams {
  int width = 320;
  int height = 240;
  int frames = 150;
  double fps = 15.0;  // the spherical robot's capture rate
  double speed = 1.0; // the fish's speed along its path (1: one figure-of-eight in 9 s, up to ~80 px/s at 320x240)
  std::uint32_t seed = 1;
  FishPath path = FishPath::figure_eight;  // last, so that {w, h, frames, fps, speed, seed} still reads the same
};

class SyntheticScene {
 public:
  explicit SyntheticScene(const SyntheticSceneParams& params = {});
  const SyntheticSceneParams& params() const { return params_; }
  HostImage frame(int index) const;   // B,G,R
  Box target_box(int index) const;    // the fish's true box (clipped to the image)

 private:
  struct Fish {
    double cx, cy, rx, ry;
  };
  Fish fish(int index) const;
  Fish wander_fish(int index) const;
  Fish sized_fish(double cx, double cy) const;
  SyntheticSceneParams params_;
  std::vector<Fish> wander_;  // the wander path's fish at frames 0 .. frames-1, integrated once
};

}  // namespace aquavis
