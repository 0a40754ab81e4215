// The CPU stereo matcher's inner loops (cpu_stereo.cpp), included once per `#pragma GCC target` region
// with AQV_SGM_NS naming the namespace. Plain loops over the disparity axis that GCC vectorises for the
// region's target: 16-bit lanes for the path costs, the popcount instruction for the census distance.
// Integer arithmetic in any lane order is the reference's arithmetic, so every build gives its result.
namespace AQV_SGM_NS {

// One census row: 62 neighbour comparisons per pixel into one 64-bit word (word 0 in the low half, as
// the reference's two words). `rows` are the 7 clamped source rows, each padded by AQV_CENSUS_HALF_WIDTH
// replicated pixels on both sides.
inline void census_row(const std::uint8_t* const* rows, int w, std::uint64_t* out) {
  const std::uint8_t* centre = rows[AQV_CENSUS_HALF_HEIGHT] + AQV_CENSUS_HALF_WIDTH;
  for (int x = 0; x < w; ++x) out[x] = 0;
  int bit = 0;
  for (int dy = 0; dy < 2 * AQV_CENSUS_HALF_HEIGHT + 1; ++dy)
    for (int dx = 0; dx < 2 * AQV_CENSUS_HALF_WIDTH + 1; ++dx) {
      if (dy == AQV_CENSUS_HALF_HEIGHT && dx == AQV_CENSUS_HALF_WIDTH) continue;
      const std::uint8_t* n = rows[dy] + dx;
      for (int x = 0; x < w; ++x) out[x] |= std::uint64_t(n[x] < centre[x]) << bit;
      ++bit;
    }
}

// Costs of one row, [x][d]: the census distance to the right pixel x - (md + d), or `outside`.
inline void cost_row(const std::uint64_t* left, const std::uint64_t* right, int w, int md, int nd, std::uint8_t outside,
                     std::uint8_t* out) {
  for (int x = 0; x < w; ++x) {
    std::uint8_t* c = out + std::size_t(x) * std::size_t(nd);
    const std::uint64_t l = left[x];
    const int inside = std::min(nd, std::max(0, x - md + 1));  // disparities whose right pixel exists
    const std::uint64_t* r = right + (x - md);
    for (int d = 0; d < inside; ++d) c[d] = std::uint8_t(__builtin_popcountll(l ^ r[-d]));
    for (int d = inside; d < nd; ++d) c[d] = outside;
  }
}

// One step of one path: out = C + min(prev, prev(d -+ 1) + P1, m + P2) - m, sum += out; returns the
// minimum of out. `prev` has one pad on each side holding kPathPad, so the d - 1 / d + 1 neighbours of
// the ends never win; a path's first pixel reads the zero vector, which makes out = C.
inline std::uint16_t path_step(const std::uint16_t* prev, std::uint16_t prev_min, const std::uint8_t* cost, int nd,
                               std::uint16_t p1, std::uint16_t p2, std::uint16_t* out, std::uint16_t* sum) {
  const std::uint16_t jump = std::uint16_t(prev_min + p2);
  std::uint16_t least = 0xffff;
  for (int d = 0; d < nd; ++d) {
    const std::uint16_t side = std::uint16_t(std::min(prev[d - 1], prev[d + 1]) + p1);
    const std::uint16_t best = std::min(std::min(prev[d], side), jump);
    const std::uint16_t v = std::uint16_t(cost[d] + best - prev_min);
    out[d] = v;
    sum[d] = std::uint16_t(sum[d] + v);
    least = std::min(least, v);
  }
  return least;
}

// sum = a + b over n values.
inline void add_rows(const std::uint16_t* a, const std::uint16_t* b, std::size_t n, std::uint16_t* sum) {
  for (std::size_t i = 0; i < n; ++i) sum[i] = std::uint16_t(a[i] + b[i]);
}

// The winner of one pixel's costs: the smallest cost, the smallest d on ties -- one min over
// (cost << 8 | d) packed in 32 bits.
inline int winner(const std::uint16_t* s, int nd) {
  std::uint32_t best = 0xffffffffu;
  for (int d = 0; d < nd; ++d) best = std::min(best, (std::uint32_t(s[d]) << 8) | std::uint32_t(d));
  return int(best & 0xffu);
}

// Whether some d with |d - best| > 1 has s[d] * (100 - u) < s[best] * 100.
inline bool ambiguous(const std::uint16_t* s, int nd, int best, int uniqueness) {
  const std::uint32_t bound = std::uint32_t(s[best]) * 100u, scale = std::uint32_t(100 - uniqueness);
  int found = 0;
  for (int d = 0; d < nd; ++d) found |= int((d < best - 1 || d > best + 1) & (std::uint32_t(s[d]) * scale < bound));
  return found != 0;
}

// The right image's winners on one row: for each right pixel xr, the d minimising S((xr + md + d), d),
// the smallest d on ties. Visiting x in ascending order meets the d of one xr in ascending order, so a
// strict comparison keeps the first (smallest) of equal costs.
inline void right_winners(const std::uint16_t* row, int w, int md, int nd, std::uint16_t* best_cost, std::uint16_t* best_d) {
  for (int xr = 0; xr < w; ++xr) best_cost[xr] = 0xffff, best_d[xr] = 0;
  for (int x = md; x < w; ++x) {
    const std::uint16_t* s = row + std::size_t(x) * std::size_t(nd);
    const int count = std::min(nd, x - md + 1);
    const int base = x - md;  // xr for d = 0
    for (int d = 0; d < count; ++d) {
      const bool better = s[d] < best_cost[base - d];
      best_cost[base - d] = better ? s[d] : best_cost[base - d];
      best_d[base - d] = better ? std::uint16_t(d) : best_d[base - d];
    }
  }
}

}  // namespace AQV_SGM_NS
