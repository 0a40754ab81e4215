// Steering from a tracked box, as the small AUV does it: turn and climb/dive by the offset of the box
// centre from the image centre, go forward/back by the box size against a set-point, each with a dead band.
// With a stereo source, forward/back can come from the target's range against a range set-point instead.
#pragma once
#include <optional>
#include <string_view>

#include "aquavis/box.hpp"

namespace aquavis {

struct GuidanceParams {
  double size_setpoint = 0.25;  // wanted box size: sqrt(box area / frame area)
  double dead_band = 0.1;       // |offset| and |size ratio - 1| (|range ratio - 1|) within this: no command on that axis
  double range_setpoint = 0;    // > 0: wanted range to the target (the rig's units) when it is known; 0: hold the size

  bool operator==(const GuidanceParams&) const = default;
};

enum class Command { hold, forward, back, left, right, up, down };
std::string_view to_string(Command command);

// What forward/back was decided by.
enum class GuidanceBasis { size, range };
std::string_view to_string(GuidanceBasis basis);

struct Guidance {
  double offset_x = 0, offset_y = 0;  // box centre from the image centre, -1 (left/top) .. 1 (right/bottom)
  double size_ratio = 1;              // sqrt(box area / frame area) / size_setpoint; < 1: too far
  std::optional<double> range_ratio;  // by range: the target's range / range_setpoint; > 1: too far
  GuidanceBasis by = GuidanceBasis::size;
  Command command = Command::hold;    // the axis furthest outside its dead band; hold when none is
};

// `range`: the target's range when it is known this frame. Forward/back come from it when
// params.range_setpoint > 0 and it is given, else from the box size.
// Throws Error(invalid_argument) for a set-point or a dead band outside its key's range, or a range
// that is not finite and positive.
Guidance guidance_for(const Box& box, int frame_width, int frame_height, const GuidanceParams& params,
                      std::optional<double> range = std::nullopt);

}  // namespace aquavis
