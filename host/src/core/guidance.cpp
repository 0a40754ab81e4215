#include "aquavis/guidance.hpp"

#include <algorithm>
#include <cmath>

#include "aquavis/error.hpp"
#include "aquavis/param_ranges.hpp"

namespace aquavis {

std::string_view to_string(Command c) {
  switch (c) {
    case Command::hold: return "hold";
    case Command::forward: return "forward";
    case Command::back: return "back";
    case Command::left: return "left";
    case Command::right: return "right";
    case Command::up: return "up";
    case Command::down: return "down";
  }
  return "hold";
}

std::string_view to_string(GuidanceBasis basis) { return basis == GuidanceBasis::range ? "range" : "size"; }

Guidance guidance_for(const Box& box, int frame_width, int frame_height, const GuidanceParams& p, std::optional<double> range) {
  // The keys' ranges (param_ranges.cpp), looked up once: this runs on every tracked frame.
  static const ParamRange& setpoint_range = param_range("guidance.size_setpoint");
  static const ParamRange& dead_band_range = param_range("guidance.dead_band");
  static const ParamRange& range_setpoint_range = param_range("guidance.range_setpoint");
  if (!setpoint_range.contains(p.size_setpoint) || !dead_band_range.contains(p.dead_band))
    throw Error(ErrorKind::invalid_argument, "guidance: the size set-point must be " + setpoint_range.requirement() +
                                                 " and the dead band " + dead_band_range.requirement());
  if (!range_setpoint_range.contains(p.range_setpoint))
    throw Error(ErrorKind::invalid_argument, "guidance: the range set-point must be " + range_setpoint_range.requirement());
  if (range && !(std::isfinite(*range) && *range > 0))
    throw Error(ErrorKind::invalid_argument, "guidance: the target's range must be finite and > 0");
  if (frame_width < 1 || frame_height < 1) throw Error(ErrorKind::invalid_argument, "guidance: empty frame");
  Guidance g;
  const double half_w = frame_width / 2.0, half_h = frame_height / 2.0;
  g.offset_x = std::clamp((box.cx() - half_w) / half_w, -1.0, 1.0);
  g.offset_y = std::clamp((box.cy() - half_h) / half_h, -1.0, 1.0);
  g.size_ratio = std::sqrt(box.area() / (double(frame_width) * frame_height)) / p.size_setpoint;
  if (p.range_setpoint > 0 && range) {
    g.range_ratio = *range / p.range_setpoint;
    g.by = GuidanceBasis::range;
  }
  const bool by_range = g.by == GuidanceBasis::range;
  // The axis with the largest error beyond its dead band wins: one command at a time.
  const double ex = std::abs(g.offset_x) - p.dead_band, ey = std::abs(g.offset_y) - p.dead_band;
  const double ed = std::abs((by_range ? *g.range_ratio : g.size_ratio) - 1.0) - p.dead_band;
  const double worst = std::max({ex, ey, ed});
  if (worst <= 0) g.command = Command::hold;
  else if (worst == ex) g.command = g.offset_x < 0 ? Command::left : Command::right;
  else if (worst == ey) g.command = g.offset_y < 0 ? Command::up : Command::down;
  else g.command = (by_range ? *g.range_ratio > 1 : g.size_ratio < 1) ? Command::forward : Command::back;
  return g;
}

}  // namespace aquavis
