// Point clouds: the voxel-grid reduction against a sort-based reference, and PLY output (layout, values,
// atomic replacement, io errors).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "aquavis/error.hpp"
#include "aquavis/point_cloud.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

// ~100k points in [-2, 2)^3 with random colours, one in ten snapped onto a voxel boundary on every axis
// (float(k s): for s = 0.25 exactly the boundary, for 0.05 the float nearest it).
std::vector<CloudPoint> random_cloud(double voxel_size, std::size_t count = 100000) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> coordinate(-2.0f, 2.0f);
  std::uniform_int_distribution<int> channel(0, 255), cell(-40, 40), one_in(0, 9);
  std::vector<CloudPoint> points(count);
  for (CloudPoint& p : points) {
    if (one_in(rng) == 0) {
      p.x = float(cell(rng) * voxel_size), p.y = float(cell(rng) * voxel_size), p.z = float(cell(rng) * voxel_size);
    } else {
      p.x = coordinate(rng), p.y = coordinate(rng), p.z = coordinate(rng);
    }
    p.b = std::uint8_t(channel(rng)), p.g = std::uint8_t(channel(rng)), p.r = std::uint8_t(channel(rng));
  }
  return points;
}

// The straightforward reference: each point's voxel as three integers, a stable sort by voxel (so the
// points of a voxel keep their input order), then the mean of each run, the voxels put in the order of
// their first point. Same summation order and arithmetic as the hash version, so the centroids must be
// bit-identical, not just close.
std::vector<CloudPoint> reference_voxels(const std::vector<CloudPoint>& points, double s) {
  using Voxel = std::tuple<long long, long long, long long>;
  std::vector<Voxel> voxel(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    voxel[i] = {(long long)std::floor(double(points[i].x) / s), (long long)std::floor(double(points[i].y) / s),
                (long long)std::floor(double(points[i].z) / s)};
  std::vector<std::size_t> order(points.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return voxel[a] < voxel[b]; });
  std::vector<std::pair<std::size_t, CloudPoint>> runs;  // (first point, centroid)
  for (std::size_t begin = 0; begin < order.size();) {
    std::size_t end = begin;
    double x = 0, y = 0, z = 0;
    std::uint64_t b = 0, g = 0, r = 0;
    for (; end < order.size() && voxel[order[end]] == voxel[order[begin]]; ++end) {
      const CloudPoint& p = points[order[end]];
      x += p.x, y += p.y, z += p.z, b += p.b, g += p.g, r += p.r;
    }
    const double n = double(end - begin);
    const auto mean = [n](std::uint64_t sum) { return std::uint8_t(std::lround(double(sum) / n)); };
    runs.push_back({order[begin], {float(x / n), float(y / n), float(z / n), mean(b), mean(g), mean(r)}});
    begin = end;
  }
  std::sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<CloudPoint> result;
  for (const auto& run : runs) result.push_back(run.second);
  return result;
}

struct Ply {
  std::string header;
  std::vector<CloudPoint> points;
};

// A reader of exactly what write_ply promises: the header up to "end_header\n", then 15 bytes a point.
Ply read_ply(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string end = "end_header\n";
  const std::size_t body = bytes.find(end);
  if (body == std::string::npos) throw std::runtime_error("no end_header in " + path.string());
  Ply ply{bytes.substr(0, body + end.size()), {}};
  const std::size_t count_at = ply.header.find("element vertex ") + 15;
  const std::size_t count = std::stoul(ply.header.substr(count_at));
  if (bytes.size() != ply.header.size() + 15 * count) throw std::runtime_error("wrong body size in " + path.string());
  const auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(std::uint8_t(bytes[at + std::size_t(i)])) << (8 * i);
    return v;
  };
  for (std::size_t i = 0, at = ply.header.size(); i < count; ++i, at += 15) {
    const auto u8 = [&](std::size_t k) { return std::uint8_t(bytes[at + k]); };
    ply.points.push_back({std::bit_cast<float>(u32(at)), std::bit_cast<float>(u32(at + 4)), std::bit_cast<float>(u32(at + 8)),
                          u8(14), u8(13), u8(12)});  // red green blue on disk
  }
  return ply;
}

std::string header_for(std::size_t count) {
  return "ply\nformat binary_little_endian 1.0\ncomment aquavis point cloud\nelement vertex " + std::to_string(count) +
         "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
         "property uchar blue\nend_header\n";
}

// A fresh folder under the system's temporary folder, removed at the end of the test.
struct ScratchFolder {
  fs::path path = fs::temp_directory_path() / ("aquavis_ply_test_" + std::to_string(::getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  ScratchFolder() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~ScratchFolder() { fs::remove_all(path); }
  std::vector<fs::path> entries() const {
    std::vector<fs::path> names;
    for (const auto& entry : fs::directory_iterator(path)) names.push_back(entry.path().filename());
    std::sort(names.begin(), names.end());
    return names;
  }
};

void expect_io_error_naming(const fs::path& path, const std::vector<CloudPoint>& points) {
  try {
    write_ply(path, points);
    ADD_FAILURE() << "no error writing " << path;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::io) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(StereoVoxelGrid, EqualsTheSortReferenceOnARandomCloud) {
  for (const double s : {0.05, 0.25}) {
    const std::vector<CloudPoint> points = random_cloud(s);
    const std::vector<CloudPoint> voxels = voxel_downsample(points, s);
    const std::vector<CloudPoint> expected = reference_voxels(points, s);
    ASSERT_EQ(voxels.size(), expected.size()) << "voxel size " << s;
    for (std::size_t i = 0; i < voxels.size(); ++i) ASSERT_EQ(voxels[i], expected[i]) << "voxel " << i << ", size " << s;
    EXPECT_EQ(voxel_downsample(points, s), voxels);  // deterministic
    EXPECT_GT(voxels.size(), 1000u);
    EXPECT_LT(voxels.size(), points.size());
  }
}

TEST(StereoVoxelGrid, BoundariesNegativesAndMeans) {
  // Edge 0.25 (exact in binary): a point on a boundary belongs to the voxel above it.
  const std::vector<CloudPoint> points = {
      {-0.25f, 0, 0, 0, 0, 0}, {-0.0001f, 0, 0, 10, 0, 0}, {0, 0, 0, 20, 0, 0}, {0.2499f, 0, 0, 21, 0, 0},
      {0.25f, 0, 0, 30, 0, 0}, {-0.5f, -0.5f, -0.5f, 1, 2, 3}, {-0.26f, -0.01f, -0.3f, 200, 100, 0}};
  const std::vector<CloudPoint> voxels = voxel_downsample(points, 0.25);
  ASSERT_EQ(voxels.size(), 5u);
  // Voxel (-1, 0, 0): -0.25 and -0.0001, in first-appearance order.
  EXPECT_EQ(voxels[0], (CloudPoint{float((-0.25 + double(-0.0001f)) / 2), 0, 0, 5, 0, 0}));
  EXPECT_EQ(voxels[1], (CloudPoint{float(double(0.2499f) / 2), 0, 0, 21, 0, 0}));  // (0, 0, 0); 20.5 rounds up
  EXPECT_EQ(voxels[2], (CloudPoint{0.25f, 0, 0, 30, 0, 0}));                       // (1, 0, 0)
  EXPECT_EQ(voxels[3], (CloudPoint{-0.5f, -0.5f, -0.5f, 1, 2, 3}));                // (-2, -2, -2)
  EXPECT_EQ(voxels[4], (CloudPoint{-0.26f, -0.01f, -0.3f, 200, 100, 0}));          // (-2, -1, -2)
  EXPECT_TRUE(voxel_downsample({}, 0.05).empty());
}

TEST(StereoVoxelGrid, BadInputsAreClearErrors) {
  const std::vector<CloudPoint> points = {{0, 0, 0, 0, 0, 0}};
  EXPECT_THROW(voxel_downsample(points, 0), Error);
  EXPECT_THROW(voxel_downsample(points, -0.05), Error);
  EXPECT_THROW(voxel_downsample(points, std::nan("")), Error);
  const std::vector<CloudPoint> far = {{0, 0, 0, 0, 0, 0}, {1e6f, 0, 0, 0, 0, 0}};  // 2e7 voxels of 5 cm
  try {
    voxel_downsample(far, 0.05);
    ADD_FAILURE() << "no error for a point beyond the grid";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("point 1"), std::string::npos) << e.what();
  }
  const std::vector<CloudPoint> nan = {{0, std::numeric_limits<float>::quiet_NaN(), 0, 0, 0, 0}};
  EXPECT_THROW(voxel_downsample(nan, 0.05), Error);
}

TEST(StereoPly, HeaderAndValuesRoundTrip) {
  const ScratchFolder folder;
  const fs::path path = folder.path / "cloud.ply";
  const std::vector<CloudPoint> points = {{1.5f, -2.25f, 3.0f, 10, 20, 30}, {-0.0f, 1e-7f, 1234.5f, 255, 0, 128}};
  write_ply(path, points);
  const Ply ply = read_ply(path);
  EXPECT_EQ(ply.header, header_for(2));
  ASSERT_EQ(ply.points.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(std::bit_cast<std::uint32_t>(ply.points[i].x), std::bit_cast<std::uint32_t>(points[i].x));
    EXPECT_EQ(ply.points[i], points[i]);
  }
  // Replacing it: the new content, and no temporary file left beside it.
  const std::vector<CloudPoint> more = random_cloud(0.05, 10000);
  write_ply(path, more);
  EXPECT_EQ(read_ply(path).points, more);
  write_ply(path, {});
  EXPECT_EQ(read_ply(path).header, header_for(0));
  EXPECT_EQ(folder.entries(), std::vector<fs::path>{"cloud.ply"});
}

TEST(StereoPly, FailuresAreIoErrorsAndLoseNothing) {
  const ScratchFolder folder;
  const std::vector<CloudPoint> points = random_cloud(0.05, 20000);  // 300 kB
  // Not a regular file: a device (renaming over it would replace it) and a folder.
  expect_io_error_naming("/dev/full", points);
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  expect_io_error_naming(folder.path, points);
  EXPECT_TRUE(fs::is_directory(folder.path));
  // A folder that does not exist.
  expect_io_error_naming(folder.path / "missing" / "cloud.ply", points);
  EXPECT_FALSE(fs::exists(folder.path / "missing"));

  // A write that fails half-way (the file-size limit, which binds root too): the old file is intact and
  // no temporary file is left.
  const fs::path path = folder.path / "cloud.ply";
  const std::vector<CloudPoint> old = {{1, 2, 3, 4, 5, 6}};
  write_ply(path, old);
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  rlimit small = saved;
  small.rlim_cur = 64 * 1024;
  const auto previous_handler = ::signal(SIGXFSZ, SIG_IGN);  // write() then fails with EFBIG
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  try {
    write_ply(path, points);
  } catch (const Error& e) {
    threw = true;
    EXPECT_EQ(e.kind(), ErrorKind::io);
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
  ::signal(SIGXFSZ, previous_handler);
  EXPECT_TRUE(threw);
  EXPECT_EQ(read_ply(path).points, old);
  EXPECT_EQ(folder.entries(), std::vector<fs::path>{"cloud.ply"});
}
