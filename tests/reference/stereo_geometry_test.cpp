// Stereo geometry on the host: reprojection with Q, depth maps, the visual altimeter (depth_in_box) on a
// synthetic rig looking at a tilted seabed, the rig's depth resolution (the seed's 15.5 mm per pixel at
// 1 m), and depth from pressure.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "aquavis/depth.hpp"
#include "aquavis/error.hpp"
#include "aquavis/point_cloud.hpp"

using namespace aquavis;

namespace {

// The synthetic rig: 640x480, f = 550 px, baseline 0.12 m, principal point at the centre of the pixel
// grid (pixel indices are pixel centres, as in OpenCV).
constexpr int rig_width = 640, rig_height = 480;
constexpr double rig_f = 550, rig_baseline = 0.12, rig_cx = (rig_width - 1) / 2.0, rig_cy = (rig_height - 1) / 2.0;

// Q as cv::stereoRectify builds it for a horizontal rig: [1 0 0 -cx; 0 1 0 -cy; 0 0 0 f; 0 0 -1/Tx (cx - cx')/Tx],
// Tx = -B (the right camera sits at +B along x), cx' = cx.
std::array<double, 16> rig_q() {
  const double tx = -rig_baseline;
  return {1, 0, 0, -rig_cx, 0, 1, 0, -rig_cy, 0, 0, 0, rig_f, 0, 0, -1 / tx, (rig_cx - rig_cx) / tx};
}

// A plane n . P = h in the camera frame (x right, y down, z forward).
struct Plane {
  double nx, ny, nz, h;
  // Z of the point seen at pixel (u, v): the ray ((u - cx)/f, (v - cy)/f, 1) t meets the plane at t = Z.
  double depth_at(double u, double v) const { return h / (nx * (u - rig_cx) / rig_f + ny * (v - rig_cy) / rig_f + nz); }
};

// A seabed whose distance along the optical axis is `axis_depth`, tilted by rotations about x and y.
Plane seabed(double axis_depth, double tilt_x_deg, double tilt_y_deg) {
  const double ax = tilt_x_deg * M_PI / 180, ay = tilt_y_deg * M_PI / 180;
  // (0, 0, 1) rotated about x, then about y.
  const double nx = std::sin(ay) * std::cos(ax), ny = -std::sin(ax), nz = std::cos(ay) * std::cos(ax);
  return {nx, ny, nz, axis_depth * nz};
}

void set16(HostImage& image, int u, int v, std::int16_t value) {
  std::memcpy(image.bytes.data() + (std::size_t(v) * std::size_t(image.desc.width) + std::size_t(u)) * 2, &value, 2);
}
std::int16_t get16(const HostImage& image, int u, int v) {
  std::int16_t value;
  std::memcpy(&value, image.bytes.data() + (std::size_t(v) * std::size_t(image.desc.width) + std::size_t(u)) * 2, 2);
  return value;
}

// The plane's disparity f B / Z per pixel, rounded to 1/16 px as a matcher stores it; about one pixel in
// eleven (a fixed pseudo-random pattern) and a 60x40 block (an occlusion) have no disparity.
HostImage render_disparity(const Plane& plane) {
  HostImage disparity(ImageDesc{rig_width, rig_height, 1, PixelFormat::s16});
  std::uint32_t state = 12345;
  for (int v = 0; v < rig_height; ++v)
    for (int u = 0; u < rig_width; ++u) {
      state = state * 1664525u + 1013904223u;
      const bool hole = (state >> 16) % 11 == 0 || (u >= 420 && u < 480 && v >= 320 && v < 360);
      const double d = rig_f * rig_baseline / plane.depth_at(u, v);
      set16(disparity, u, v, hole ? std::int16_t(-16) : std::int16_t(std::lround(16 * d)));
    }
  return disparity;
}

// The p-quantile of a sorted vector, linearly interpolated between ranks (what DepthStats promises).
double sorted_quantile(const std::vector<double>& sorted, double p) {
  const double rank = double(sorted.size() - 1) * p;
  const std::size_t low = std::size_t(rank);
  const double fraction = rank - double(low);
  return fraction == 0 ? sorted[low] : sorted[low] + fraction * (sorted[low + 1] - sorted[low]);
}

const std::array<double, 16> identity_q = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  // Z = d

HostImage row_of_disparities(const std::vector<std::int16_t>& values) {
  HostImage disparity(ImageDesc{int(values.size()), 1, 1, PixelFormat::s16});
  for (std::size_t i = 0; i < values.size(); ++i) set16(disparity, int(i), 0, values[i]);
  return disparity;
}

}  // namespace

TEST(StereoReprojection, PointsFollowQAndLieOnThePlane) {
  const Plane plane = seabed(2.0, 5, 3);
  const HostImage disparity = render_disparity(plane);
  const std::vector<CloudPoint> points = reproject_to_points(disparity.view(), {}, rig_q());
  std::size_t k = 0, valid = 0;
  for (int v = 0; v < rig_height; ++v)
    for (int u = 0; u < rig_width; ++u) {
      const std::int16_t d16 = get16(disparity, u, v);
      if (d16 < 0) continue;
      ++valid;
      ASSERT_LT(k, points.size());
      const CloudPoint& p = points[k++];  // raster order
      const double z = rig_f * rig_baseline / (d16 / 16.0);
      EXPECT_NEAR(p.z, z, 1e-6 * z);
      EXPECT_NEAR(p.x, (u - rig_cx) * z / rig_f, 1e-6 * z);
      EXPECT_NEAR(p.y, (v - rig_cy) * z / rig_f, 1e-6 * z);
      EXPECT_EQ(p.b, 255);  // no colour: white
      // Rounding d to 1/16 px moves Z by at most (1/32) / d of itself: about 0.1 % here.
      const double true_z = plane.depth_at(u, v);
      EXPECT_NEAR(p.z, true_z, true_z * (1.0 / 32) / (d16 / 16.0 - 1.0 / 32)) << u << "," << v;
    }
  EXPECT_EQ(points.size(), valid);
  EXPECT_GT(valid, std::size_t(rig_width * rig_height * 8 / 10));
}

TEST(StereoReprojection, ColourRegionAndDepthLimits) {
  // 4x2 disparities: Z = 1..8 with the identity Q, one invalid, one at W = 0 (d = 0 with the rig's Q).
  HostImage disparity(ImageDesc{4, 2, 1, PixelFormat::s16});
  for (int i = 0; i < 8; ++i) set16(disparity, i % 4, i / 4, std::int16_t(16 * (i + 1)));
  set16(disparity, 2, 0, -1);
  HostImage bgr(ImageDesc{4, 2, 3, PixelFormat::u8});
  for (std::size_t i = 0; i < bgr.bytes.size(); ++i) bgr.bytes[i] = std::uint8_t(i);
  const std::vector<CloudPoint> all = reproject_to_points(disparity.view(), bgr.view(), identity_q);
  ASSERT_EQ(all.size(), 7u);
  EXPECT_EQ(all[2], (CloudPoint{3, 0, 4, 9, 10, 11}));  // pixel (3, 0): x = u, y = v, z = d; B,G,R of that pixel

  HostImage grey(ImageDesc{4, 2, 1, PixelFormat::u8});
  for (std::size_t i = 0; i < grey.bytes.size(); ++i) grey.bytes[i] = std::uint8_t(100 + i);
  ReprojectOptions options;
  options.region = Box{1, 1, 10, 10};  // pixels (1..3, 1), clipped
  options.min_depth = 6.5;
  const std::vector<CloudPoint> some = reproject_to_points(disparity.view(), grey.view(), identity_q, options);
  ASSERT_EQ(some.size(), 2u);  // Z = 7, 8
  EXPECT_EQ(some[0], (CloudPoint{2, 1, 7, 106, 106, 106}));
  EXPECT_EQ(some[1], (CloudPoint{3, 1, 8, 107, 107, 107}));
  options = {};
  options.max_depth = 2;
  EXPECT_EQ(reproject_to_points(disparity.view(), {}, identity_q, options).size(), 2u);

  // d = 0 gives W = 0 with the rig's Q: at infinity, no point.
  const HostImage zero = row_of_disparities({0, 16 * 33});
  const std::vector<CloudPoint> one = reproject_to_points(zero.view(), {}, rig_q());
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].z, 2.0, 1e-6);
}

TEST(StereoReprojection, BadInputsAreClearErrors) {
  const HostImage disparity = row_of_disparities({16, 32});
  HostImage wrong_format(ImageDesc{2, 1, 1, PixelFormat::u8});
  EXPECT_THROW(reproject_to_points(wrong_format.view(), {}, identity_q), Error);
  HostImage small_colour(ImageDesc{1, 1, 3, PixelFormat::u8});
  EXPECT_THROW(reproject_to_points(disparity.view(), small_colour.view(), identity_q), Error);
  std::array<double, 16> nan_q = identity_q;
  nan_q[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(reproject_to_points(disparity.view(), {}, nan_q), Error);
  ReprojectOptions backwards;
  backwards.min_depth = 3, backwards.max_depth = 1;
  try {
    reproject_to_points(disparity.view(), {}, identity_q, backwards);
    ADD_FAILURE() << "no error for min depth > max depth";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("min depth"), std::string::npos) << e.what();
  }
  EXPECT_THROW(depth_map(wrong_format.view(), identity_q), Error);
}

TEST(StereoReprojection, DepthMapIsZOfEachPointAndNanWithout) {
  const HostImage disparity = render_disparity(seabed(2.0, 5, 3));
  const HostImage depth = depth_map(disparity.view(), rig_q());
  ASSERT_EQ(depth.desc, (ImageDesc{rig_width, rig_height, 1, PixelFormat::f32}));
  const std::vector<CloudPoint> points = reproject_to_points(disparity.view(), {}, rig_q());
  std::size_t k = 0;
  for (int v = 0; v < rig_height; ++v)
    for (int u = 0; u < rig_width; ++u) {
      float z;
      std::memcpy(&z, depth.bytes.data() + (std::size_t(v) * rig_width + std::size_t(u)) * 4, 4);
      if (get16(disparity, u, v) < 0) {
        EXPECT_TRUE(std::isnan(z));
      } else {
        ASSERT_LT(k, points.size());
        EXPECT_EQ(z, points[k++].z);
      }
    }
  EXPECT_EQ(k, points.size());
}

TEST(StereoAltimeter, MedianOfATiltedSeabedWithinOnePercent) {
  const Plane plane = seabed(2.0, 5, 3);
  const HostImage disparity = render_disparity(plane);
  // A bottom-looking region off the centre, overlapping the occlusion.
  const Box box{360, 280, 160, 120};
  const std::optional<DepthStats> stats = depth_in_box(disparity.view(), rig_q(), box);
  ASSERT_TRUE(stats.has_value());
  // The true distance along the optical axis at the box centre (pixel coordinates: cx() - 0.5).
  const double true_z = plane.depth_at(box.cx() - 0.5, box.cy() - 0.5);
  EXPECT_NEAR(stats->median, true_z, 0.01 * true_z);

  // The statistics against a sort of the same depths.
  std::vector<double> depths;
  for (int v = 280; v < 400; ++v)
    for (int u = 360; u < 520; ++u)
      if (const std::int16_t d16 = get16(disparity, u, v); d16 >= 0) depths.push_back(rig_f * rig_baseline / (d16 / 16.0));
  std::sort(depths.begin(), depths.end());
  ASSERT_EQ(stats->samples, depths.size());
  // Z here is f B / d, in the library f / (d / B): a few ulps of 2 m apart, hence 1e-12 m, not equality.
  constexpr double tolerance = 1e-12;
  const double median = sorted_quantile(depths, 0.5);
  EXPECT_NEAR(stats->median, median, tolerance);
  EXPECT_NEAR(stats->iqr, sorted_quantile(depths, 0.75) - sorted_quantile(depths, 0.25), tolerance);
  std::vector<double> deviations;
  for (double z : depths) deviations.push_back(std::abs(z - median));
  std::sort(deviations.begin(), deviations.end());
  EXPECT_NEAR(stats->mad, sorted_quantile(deviations, 0.5), tolerance);
  // The tilt spreads the depths over centimetres.
  EXPECT_GT(stats->iqr, 0.005);
  EXPECT_GT(stats->mad, 0.0025);
}

TEST(StereoAltimeter, FlatSeabedHasNoSpread) {
  // Fronto-parallel at 2 m: d = f B / Z = 33 px exactly.
  const HostImage disparity = render_disparity(seabed(2.0, 0, 0));
  const std::optional<DepthStats> stats = depth_in_box(disparity.view(), rig_q(), Box{0, 0, rig_width, rig_height});
  ASSERT_TRUE(stats.has_value());
  EXPECT_DOUBLE_EQ(stats->median, 2.0);
  EXPECT_EQ(stats->iqr, 0.0);
  EXPECT_EQ(stats->mad, 0.0);
}

TEST(StereoAltimeter, QuantilesClippingAndNoSamples) {
  // Z = 1, 2, 3, 4 and an invalid pixel: median 2.5, Q1 1.75, Q3 3.25; |Z - 2.5| = 1.5, .5, .5, 1.5.
  const HostImage disparity = row_of_disparities({16, 48, -16, 64, 32});
  const std::optional<DepthStats> stats = depth_in_box(disparity.view(), identity_q, Box{-3, -1, 20, 5});  // clipped
  ASSERT_TRUE(stats.has_value());
  EXPECT_EQ(stats->samples, 4u);
  EXPECT_DOUBLE_EQ(stats->median, 2.5);
  EXPECT_DOUBLE_EQ(stats->iqr, 1.5);
  EXPECT_DOUBLE_EQ(stats->mad, 1.0);
  // Pixels whose centre lies inside: [0.5, 2.5) holds the centres of pixels 0 and 1.
  const std::optional<DepthStats> two = depth_in_box(disparity.view(), identity_q, Box{0.5, 0, 2, 1});
  ASSERT_TRUE(two.has_value());
  EXPECT_EQ(two->samples, 2u);
  EXPECT_DOUBLE_EQ(two->median, 2.0);
  EXPECT_FALSE(depth_in_box(disparity.view(), identity_q, Box{2, 0, 1, 1}).has_value());   // the invalid pixel
  EXPECT_FALSE(depth_in_box(disparity.view(), identity_q, Box{10, 0, 5, 1}).has_value());  // outside
  EXPECT_FALSE(depth_in_box(disparity.view(), identity_q, Box{0, 0, 0, 1}).has_value());   // no area
  EXPECT_THROW(depth_in_box(disparity.view(), identity_q, Box{std::nan(""), 0, 1, 1}), Error);
}

TEST(StereoRig, SeedDepthResolutionOfTheBumblebee) {
  // Seed 004: baseline 12 cm, 2.5 mm lens on 4.65 um pixels -> 15.5 mm per pixel of disparity at 1 m.
  const double f = 2.5 / 0.00465;  // 537.6 px
  const double resolution = depth_resolution(f, 0.12, 1.0);
  EXPECT_NEAR(resolution * 1000, 15.5, 0.05);
  // Consistent with Z = f B / d: one pixel of disparity around the depth's disparity spans that much.
  const double d = f * 0.12 / 1.0;
  EXPECT_DOUBLE_EQ(depth_from_disparity(f, 0.12, d), 1.0);
  const double span = depth_from_disparity(f, 0.12, d - 0.5) - depth_from_disparity(f, 0.12, d + 0.5);
  EXPECT_NEAR(span, resolution, 1e-4 * resolution);
  // Quadratic in depth.
  EXPECT_DOUBLE_EQ(depth_resolution(f, 0.12, 2.0), 4 * resolution);
  EXPECT_THROW(depth_resolution(0, 0.12, 1), Error);
  EXPECT_THROW(depth_resolution(f, -0.12, 1), Error);
  EXPECT_THROW(depth_from_disparity(f, 0.12, 0), Error);
  EXPECT_THROW(depth_from_disparity(f, 0.12, std::nan("")), Error);
}

TEST(StereoWaterDepth, PressureToDepthWithThePresets) {
  const double g = 9.80665, p_atm = 101325;
  EXPECT_DOUBLE_EQ(depth_from_pressure(p_atm + 1025 * g * 10), 10.0);  // sea water by default
  EXPECT_DOUBLE_EQ(depth_from_pressure(p_atm + 997 * g * 10, WaterParams::fresh_water()), 10.0);
  EXPECT_NEAR(depth_from_pressure(p_atm + 1025 * g * 10, WaterParams::fresh_water()), 10.0 * 1025 / 997, 1e-9);
  EXPECT_EQ(depth_from_pressure(p_atm), 0.0);
  WaterParams lake = WaterParams::fresh_water();
  lake.atmospheric_pressure = 90000;  // at altitude
  EXPECT_DOUBLE_EQ(depth_from_pressure(90000 + 997 * g * 3, lake), 3.0);
  try {
    depth_from_pressure(2e5, WaterParams{-1000, p_atm, g});
    ADD_FAILURE() << "no error for a negative density";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("density"), std::string::npos) << e.what();
  }
  EXPECT_THROW(depth_from_pressure(std::nan("")), Error);
  EXPECT_THROW(depth_from_pressure(-1), Error);
  EXPECT_THROW(depth_from_pressure(2e5, WaterParams{std::nan(""), p_atm, g}), Error);
  EXPECT_THROW(depth_from_pressure(2e5, WaterParams{1025, p_atm, 0}), Error);
}
