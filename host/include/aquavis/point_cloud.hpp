// Point clouds from a disparity map: reprojection with the rig's Q, a voxel-grid reduction and PLY output
// (docs/stereo-3d.md). Units are the rig's (metres when the calibration's square size is in metres); the
// camera frame is OpenCV's rectified left camera: x right, y down, z forward.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "aquavis/box.hpp"
#include "aquavis/image.hpp"

namespace aquavis {

struct CloudPoint {
  float x, y, z;
  std::uint8_t b, g, r;
  bool operator==(const CloudPoint&) const = default;
};

struct ReprojectOptions {
  std::optional<Box> region;  // pixels whose centre lies inside; none: the whole image (clipped to it either way)
  double min_depth = 0;       // keep points with min_depth <= Z <= max_depth
  double max_depth = std::numeric_limits<double>::infinity();
};

// One point per valid pixel: [X Y Z W]' = Q [u v d 1]' with u, v the pixel's column and row and d its
// disparity in pixels, point = (X, Y, Z) / W, in raster order. `disparity16` is PixelFormat::s16, one
// channel, holding disparity x 16; a negative sample has no disparity and is skipped, as is a pixel with
// W <= 0 (at infinity or behind the rig). `q` is cv::stereoRectify's Q, row-major. `colour` is an 8-bit
// grey or B,G,R image of the same size, or has data == nullptr: the points are then white.
// Throws Error(invalid_argument) for a wrong format or size, a non-finite Q, or bad depth limits.
std::vector<CloudPoint> reproject_to_points(ConstImageView disparity16, ConstImageView colour, const std::array<double, 16>& q,
                                            const ReprojectOptions& options = {});

// Z per pixel (PixelFormat::f32, one channel, the disparity's size); NaN where reproject_to_points would
// give no point. Same inputs and errors.
HostImage depth_map(ConstImageView disparity16, const std::array<double, 16>& q);

// One point per occupied voxel of edge `voxel_size` (voxel (floor(x/s), floor(y/s), floor(z/s)), so a
// point on a boundary belongs to the voxel above it): the centroid of its points and their mean colour
// (rounded to nearest). Voxels come in the order of their first point, so the output is a function of the
// input order alone. Throws Error(invalid_argument) for a voxel size that is not finite and positive, or
// a point that is not finite or lies beyond 2^20 voxels from the origin on some axis.
std::vector<CloudPoint> voxel_downsample(std::span<const CloudPoint> points, double voxel_size = 0.05);

// PLY, binary_little_endian 1.0: `element vertex N`, float x y z, uchar red green blue (15 bytes a
// point). Written to a temporary file in the same folder, then renamed over `path`: a failure leaves
// any existing file as it was and no partial file. Throws Error(io) naming the path on failure,
// including a path that exists and is not a regular file (a device such as /dev/full, a folder).
void write_ply(const std::filesystem::path& path, std::span<const CloudPoint> points);

}  // namespace aquavis
