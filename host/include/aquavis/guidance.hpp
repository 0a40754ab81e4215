// Steering from a tracked box, as the small AUV does it: turn and climb/dive by the offset of the box
// centre from the image centre, go forward/back by the box size against a set-point, each with a dead band.
#pragma once
#include <string_view>

#include "aquavis/box.hpp"

namespace aquavis {

struct GuidanceParams {
  double size_setpoint = 0.25;  // wanted box size: sqrt(box area / frame area)
  double dead_band = 0.1;       // |offset| and |size ratio - 1| within this: no command on that axis

  bool operator==(const GuidanceParams&) const = default;
};

enum class Command { hold, forward, back, left, right, up, down };
std::string_view to_string(Command command);

struct Guidance {
  double offset_x = 0, offset_y = 0;  // box centre from the image centre, -1 (left/top) .. 1 (right/bottom)
  double size_ratio = 1;              // sqrt(box area / frame area) / size_setpoint; < 1: too far
  Command command = Command::hold;    // the axis furthest outside its dead band; hold when none is
};

// Throws Error(invalid_argument) for a non-positive set-point or a dead band outside [0, 1).
Guidance guidance_for(const Box& box, int frame_width, int frame_height, const GuidanceParams& params);

}  // namespace aquavis
