// The voxel-grid reduction (aquavis/point_cloud.hpp): a hash map from the packed voxel coordinates to
// an accumulator, the accumulators kept in the order of their first point.
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "aquavis/error.hpp"
#include "aquavis/point_cloud.hpp"

namespace aquavis {

namespace {

constexpr double voxel_limit = 1 << 20;  // 21 bits per axis in the 64-bit key

struct VoxelSum {
  double x = 0, y = 0, z = 0;
  std::uint64_t b = 0, g = 0, r = 0, count = 0;
};

// splitmix64's finaliser: libstdc++ hashes integers as themselves, and packed keys of a compact cloud
// differ mostly in a few middle bits.
struct VoxelKeyHash {
  std::size_t operator()(std::uint64_t key) const {
    key = (key ^ (key >> 30)) * 0xbf58476d1ce4e5b9ull;
    key = (key ^ (key >> 27)) * 0x94d049bb133111ebull;
    return std::size_t(key ^ (key >> 31));
  }
};

[[noreturn]] void out_of_grid(std::size_t index, const CloudPoint& p, double voxel_size) {
  throw Error(ErrorKind::invalid_argument, "voxel grid: point " + std::to_string(index) + " (" + std::to_string(p.x) + ", " +
                                               std::to_string(p.y) + ", " + std::to_string(p.z) +
                                               ") is not finite or lies beyond 2^20 voxels of " + std::to_string(voxel_size) +
                                               " from the origin");
}

std::uint8_t mean_channel(std::uint64_t sum, std::uint64_t count) { return std::uint8_t((sum + count / 2) / count); }

}  // namespace

std::vector<CloudPoint> voxel_downsample(std::span<const CloudPoint> points, double voxel_size) {
  if (!std::isfinite(voxel_size) || !(voxel_size > 0))
    throw Error(ErrorKind::invalid_argument, "voxel grid: the voxel size must be finite and positive, got " + std::to_string(voxel_size));
  std::unordered_map<std::uint64_t, std::size_t, VoxelKeyHash> slot_of_key;
  std::vector<VoxelSum> sums;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const CloudPoint& p = points[i];
    std::uint64_t key = 0;
    for (const float coordinate : {p.x, p.y, p.z}) {
      const double cell = std::floor(double(coordinate) / voxel_size);
      if (!(cell >= -voxel_limit && cell < voxel_limit)) out_of_grid(i, p, voxel_size);  // NaN fails too
      key = (key << 21) | std::uint64_t(cell + voxel_limit);
    }
    const auto [it, inserted] = slot_of_key.try_emplace(key, sums.size());
    if (inserted) sums.emplace_back();
    VoxelSum& sum = sums[it->second];
    sum.x += p.x, sum.y += p.y, sum.z += p.z;
    sum.b += p.b, sum.g += p.g, sum.r += p.r;
    ++sum.count;
  }
  std::vector<CloudPoint> centroids;
  centroids.reserve(sums.size());
  for (const VoxelSum& s : sums) {
    const double n = double(s.count);
    centroids.push_back({float(s.x / n), float(s.y / n), float(s.z / n), mean_channel(s.b, s.count),
                         mean_channel(s.g, s.count), mean_channel(s.r, s.count)});
  }
  return centroids;
}

}  // namespace aquavis
