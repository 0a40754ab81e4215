// Depth from stereo and from pressure: the visual altimeter and the range to a target (median depth in a
// box of a disparity map), the depth resolution of a rig, and depth below the surface from a pressure
// sensor (docs/stereo-3d.md).
#pragma once
#include <array>
#include <cstddef>
#include <optional>

#include "aquavis/box.hpp"
#include "aquavis/image.hpp"

namespace aquavis {

// Statistics of Z (the rig's units, along the optical axis, not the Euclidean range) over a box.
struct DepthStats {
  std::size_t samples = 0;  // valid pixels inside the box
  double median = 0;        // median Z
  double iqr = 0;           // interquartile range: Q3 - Q1 (quantiles interpolated linearly between ranks)
  double mad = 0;           // median absolute deviation from the median, unscaled (x 1.4826 ~ sigma of a normal)
};

// Over the pixels of `disparity16` (as in reproject_to_points) whose centre lies inside `box`, clipped
// to the image, that have a disparity and W > 0. nullopt when there is none. The visual altimeter is this
// over a bottom-looking region; the range to a target is this over the target's box.
// Throws Error(invalid_argument) for a wrong format, a non-finite Q or a non-finite box.
std::optional<DepthStats> depth_in_box(ConstImageView disparity16, const std::array<double, 16>& q, const Box& box);

// Z = f B / d of a rectified horizontal rig: focal length in pixels, baseline in the rig's units,
// disparity in pixels. Throws Error(invalid_argument) unless all are finite and positive.
double depth_from_disparity(double focal_px, double baseline, double disparity_px);

// The depth change of one pixel of disparity at depth Z: |dZ/dd| = Z^2 / (f B), in the rig's units.
// Throws Error(invalid_argument) unless all are finite and positive.
double depth_resolution(double focal_px, double baseline, double depth);

struct WaterParams {
  double density = 1025;                 // kg/m^3
  double atmospheric_pressure = 101325;  // Pa, at the surface
  double gravity = 9.80665;              // m/s^2 (standard gravity)

  static constexpr WaterParams sea_water() { return {1025, 101325, 9.80665}; }
  static constexpr WaterParams fresh_water() { return {997, 101325, 9.80665}; }
  bool operator==(const WaterParams&) const = default;
};

// Depth below the surface in metres from an absolute pressure in Pa: (p - p_atm) / (rho g), uniform
// density (negative above the surface). Throws Error(invalid_argument) for a pressure or an atmospheric
// pressure that is negative or not finite, or a density or gravity that is not finite and positive.
double depth_from_pressure(double pressure_pa, const WaterParams& water = WaterParams::sea_water());

}  // namespace aquavis
