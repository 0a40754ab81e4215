// A deterministic synthetic underwater frame for benchmarks: smooth gradients, a few soft blobs, and
// noise, with a blue-green cast (red attenuated). The same seed and size give the same bytes everywhere:
// the noise comes from an integer hash, not from a standard-library distribution.
#pragma once
#include <cstdint>

#include "aquavis/image.hpp"

namespace aquavis::bench {

inline constexpr std::uint64_t kSyntheticSeed = 0xa40a5eedULL;

// B,G,R, 8-bit, tightly packed. Throws Error(invalid_argument) for a non-positive size.
HostImage make_synthetic_frame(int width, int height, std::uint64_t seed = kSyntheticSeed);

}  // namespace aquavis::bench
