// The built-in default input: a deterministic synthetic underwater scene. A sandy seabed and rocks seen
// through water that absorbs red light and scatters blue-green veiling light (haze grows with distance),
// flickering caustics, plants swaying in the surge, and one moving target (a fish) whose true box is known.
// The same (params, frame index) always gives the same pixels, on every machine.
#pragma once
#include <cstdint>

#include "aquavis/box.hpp"
#include "aquavis/image.hpp"

namespace aquavis {

struct SyntheticSceneParams {
  int width = 320;
  int height = 240;
  int frames = 150;
  double fps = 15.0;  // the spherical robot's capture rate
  double speed = 1.0; // the fish's speed along its path (1: one figure-of-eight in 9 s, up to ~80 px/s at 320x240)
  std::uint32_t seed = 1;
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
  SyntheticSceneParams params_;
};

}  // namespace aquavis
