// The CPU stereo matcher's inner loops (cpu_stereo.cpp), included once per `#pragma GCC target` region
// with AQV_SGM_NS naming the namespace. Plain loops over the disparity axis that GCC vectorises for the
// region's target: 16-bit lanes for the path costs, the popcount instruction for the census distance.
// Integer arithmetic in any lane order is the reference's arithmetic, so every build gives its result.
namespace AQV_SGM_NS {

// One census row: 62 neighbour comparisons per pixel into one 64-bit word (word 0 in the low half, as
// the reference's two words). `rows` are the 7 clamped source rows, each padded by AQV_CENSUS_HALF_WIDTH
// replicated pixels on both sides. The comparisons fill one byte per pixel for each 8 neighbours, in
// 8-bit lanes, and the 8 bytes then make the word: 64-bit lanes for every comparison took 5.7 % of a pair.
inline void census_row(const std::uint8_t* const* rows, int w, std::uint64_t* out, std::uint8_t* bytes) {
  const std::uint8_t* __restrict centre = rows[AQV_CENSUS_HALF_HEIGHT] + AQV_CENSUS_HALF_WIDTH;
  for (int i = 0; i < 8 * w; ++i) bytes[i] = 0;
  int bit = 0;
  for (int dy = 0; dy < 2 * AQV_CENSUS_HALF_HEIGHT + 1; ++dy)
    for (int dx = 0; dx < 2 * AQV_CENSUS_HALF_WIDTH + 1; ++dx) {
      if (dy == AQV_CENSUS_HALF_HEIGHT && dx == AQV_CENSUS_HALF_WIDTH) continue;
      const std::uint8_t* __restrict n = rows[dy] + dx;
      std::uint8_t* __restrict b = bytes + std::size_t(bit / 8) * std::size_t(w);
      const int shift = bit % 8;
      for (int x = 0; x < w; ++x) b[x] = std::uint8_t(b[x] | (std::uint8_t(n[x] < centre[x]) << shift));
      ++bit;
    }
  for (int x = 0; x < w; ++x) {
    std::uint64_t word = 0;
    for (int k = 0; k < 8; ++k) word |= std::uint64_t(bytes[std::size_t(k) * std::size_t(w) + std::size_t(x)]) << (8 * k);
    out[x] = word;
  }
}

// Costs of one row, [x][d]: the census distance to the right pixel x - (md + d), or `outside`.
// `reversed` is the right row's census back to front (reversed[i] = right[w - 1 - i]), so that the d
// loop reads forwards and vectorises (population count in 64-bit lanes).
inline void cost_row(const std::uint64_t* left, const std::uint64_t* reversed, int w, int md, int nd, int lanes, std::uint8_t outside,
                     std::uint8_t* out) {
  for (int x = 0; x < w; ++x) {
    std::uint8_t* __restrict c = out + std::size_t(x) * std::size_t(lanes);
    const std::uint64_t l = left[x];
    const int inside = std::min(nd, std::max(0, x - md + 1));  // disparities whose right pixel exists
    const std::uint64_t* __restrict r = reversed + (w - 1 - x + md);  // r[d] = right[x - md - d]
    for (int d = 0; d < inside; ++d) c[d] = std::uint8_t(__builtin_popcountll(l ^ r[d]));
    for (int d = inside; d < nd; ++d) c[d] = outside;
    for (int d = nd; d < lanes; ++d) c[d] = 0;  // padding: path_steps adds its penalty
  }
}

// One step of N paths at one pixel (N = 4: a sweep's horizontal, vertical and two diagonal paths; N = 2:
// horizontal and vertical): out_k = C + min(prev_k, prev_k(d -+ 1) + P1, m_k + P2_k) - m_k, and the
// pixel's sum gets every out_k (kFresh: the sum is written, not added to); least_k = min over d of out_k.
// Each prev_k has one pad on each side holding kPathPad, so the d - 1 / d + 1 neighbours of the ends
// never win; a path's first pixel reads the zero vector, which makes out = C. One loop for all N paths
// loads the costs and the sums once per pixel instead of once per path.
template <int N, bool kFresh>
inline void path_steps(const std::uint16_t* const* prev, const std::uint16_t* prev_min, const std::uint8_t* __restrict cost, int nd,
                       std::uint16_t p1, const std::uint16_t* p2, std::uint16_t* const* out, std::uint16_t* __restrict sum,
                       std::uint16_t* least, const std::uint16_t* __restrict lane_penalty) {
  static_assert(N == 2 || N == 4);
  const std::uint16_t* __restrict q0 = prev[0];
  const std::uint16_t* __restrict q1 = prev[1];
  const std::uint16_t* __restrict q2 = prev[N == 4 ? 2 : 0];
  const std::uint16_t* __restrict q3 = prev[N == 4 ? 3 : 0];
  std::uint16_t* __restrict o0 = out[0];
  std::uint16_t* __restrict o1 = out[1];
  std::uint16_t* __restrict o2 = out[N == 4 ? 2 : 0];
  std::uint16_t* __restrict o3 = out[N == 4 ? 3 : 0];
  const std::uint16_t m0 = prev_min[0], m1 = prev_min[1], m2 = N == 4 ? prev_min[2] : 0, m3 = N == 4 ? prev_min[3] : 0;
  const std::uint16_t j0 = std::uint16_t(m0 + p2[0]), j1 = std::uint16_t(m1 + p2[1]);
  const std::uint16_t j2 = N == 4 ? std::uint16_t(m2 + p2[2]) : 0, j3 = N == 4 ? std::uint16_t(m3 + p2[3]) : 0;
  std::uint16_t l0 = 0xffff, l1 = 0xffff, l2 = 0xffff, l3 = 0xffff;
  // The buffers never overlap (the sweep's rows, vectors and volumes are separate); without this GCC
  // versions the loop on run-time overlap checks and ran the scalar copy here (measured: 4x slower).
#if !defined(__clang__)
#pragma GCC ivdep
#endif
  for (int d = 0; d < nd; ++d) {
    const std::uint16_t c = std::uint16_t(cost[d] + lane_penalty[d]);
    const std::uint16_t v0 = std::uint16_t(c + std::min(std::min(q0[d], std::uint16_t(std::min(q0[d - 1], q0[d + 1]) + p1)), j0) - m0);
    const std::uint16_t v1 = std::uint16_t(c + std::min(std::min(q1[d], std::uint16_t(std::min(q1[d - 1], q1[d + 1]) + p1)), j1) - m1);
    o0[d] = v0, o1[d] = v1;
    l0 = std::min(l0, v0), l1 = std::min(l1, v1);
    std::uint16_t total = std::uint16_t(v0 + v1);
    if constexpr (N == 4) {
      const std::uint16_t v2 = std::uint16_t(c + std::min(std::min(q2[d], std::uint16_t(std::min(q2[d - 1], q2[d + 1]) + p1)), j2) - m2);
      const std::uint16_t v3 = std::uint16_t(c + std::min(std::min(q3[d], std::uint16_t(std::min(q3[d - 1], q3[d + 1]) + p1)), j3) - m3);
      o2[d] = v2, o3[d] = v3;
      l2 = std::min(l2, v2), l3 = std::min(l3, v3);
      total = std::uint16_t(total + v2 + v3);
    }
    sum[d] = kFresh ? total : std::uint16_t(sum[d] + total);
  }
  least[0] = l0, least[1] = l1;
  if constexpr (N == 4) least[2] = l2, least[3] = l3;
}
// One row of a sweep: every pixel in the sweep's column order, each path's previous pixel from the row
// buffers (or the zero vector outside the image), P2 per path from the intensity step's table.
template <int N, bool kFresh>
inline void sweep_row(const RowJob& j) {
  const std::uint16_t* prev[4];
  std::uint16_t* out[4];
  std::uint16_t prev_min[4], p2[4], least[4];
  std::uint16_t h_min = 0;
  const std::uint16_t* zero = j.zero + 1;
  for (int m = 0; m < j.w; ++m) {
    const int x = j.x_first + j.sx * m;
    const int at = j.grey[x];
    const int left = m > 0 ? j.grey[x - j.sx] : at;
    prev[0] = m > 0 ? j.horizontal[(m - 1) & 1] + 1 : zero;
    prev_min[0] = m > 0 ? h_min : 0;
    p2[0] = j.p2_of_step[at > left ? at - left : left - at];
    out[0] = j.horizontal[m & 1] + 1;
    for (int v = 1; v < N; ++v) {
      const int qx = x - j.qdx[v];
      const bool inside = !j.first_row && qx >= 0 && qx < j.w;
      const std::size_t q = std::size_t(inside ? qx : 0);
      prev[v] = inside ? j.rows_prev[v] + q * std::size_t(j.stride) + 1 : zero;
      prev_min[v] = inside ? j.mins_prev[v][q] : 0;
      const int from = inside ? j.grey_prev[qx] : at;
      p2[v] = j.p2_of_step[at > from ? at - from : from - at];
      out[v] = j.rows_cur[v] + std::size_t(x) * std::size_t(j.stride) + 1;
    }
    path_steps<N, kFresh>(prev, prev_min, j.costs + std::size_t(x) * std::size_t(j.lanes), j.lanes, j.p1, p2, out,
                          j.sums + std::size_t(x) * std::size_t(j.lanes), least, j.lane_penalty);
    h_min = least[0];
    for (int v = 1; v < N; ++v) j.mins_cur[v][x] = least[v];
  }
}

// Instantiated here, inside the includer's `#pragma GCC target` region: an instantiation made later,
// where the table takes their addresses, would be compiled for the baseline target.
#define AQV_SGM_INSTANTIATE(N, F)                                                                                       \
  template void path_steps<N, F>(const std::uint16_t* const*, const std::uint16_t*, const std::uint8_t* __restrict, int, \
                                 std::uint16_t, const std::uint16_t*, std::uint16_t* const*, std::uint16_t* __restrict,  \
                                 std::uint16_t*, const std::uint16_t* __restrict);
AQV_SGM_INSTANTIATE(2, false)
AQV_SGM_INSTANTIATE(2, true)
AQV_SGM_INSTANTIATE(4, false)
AQV_SGM_INSTANTIATE(4, true)
#undef AQV_SGM_INSTANTIATE
template void sweep_row<2, false>(const RowJob&);
template void sweep_row<2, true>(const RowJob&);
template void sweep_row<4, false>(const RowJob&);
template void sweep_row<4, true>(const RowJob&);

// sum = a + b over n values.
inline void add_rows(const std::uint16_t* a, const std::uint16_t* b, std::size_t n, std::uint16_t* sum) {
  for (std::size_t i = 0; i < n; ++i) sum[i] = std::uint16_t(a[i] + b[i]);
}

// The winner of one pixel's costs, the smallest d on ties, and whether some d with |d - best| > 1 has
// s[d] * (100 - u) < s[best] * 100 (uniqueness u > 0), i.e. s[d] < t with t = ceil(100 s[best] /
// (100 - u)) clamped to 0xffff (every sum is below it: at most 8 * 8062). Fixed-length loops: the
// winner, then the minimum away from it.
inline int winner(const std::uint16_t* __restrict s, int nd, int uniqueness, bool& ambiguous) {
  // One min over (cost << 8 | d) in 32-bit lanes gives both; GCC does not vectorise the index search
  // as a second 16-bit pass (the int induction variable narrowed to 16 bits), which cost 14 % of a frame.
  std::uint32_t packed = 0xffffffffu;
  for (int d = 0; d < nd; ++d) packed = std::min(packed, (std::uint32_t(s[d]) << 8) | std::uint32_t(d));
  const int first = int(packed & 0xffu);
  const std::uint16_t least = std::uint16_t(packed >> 8);
  ambiguous = false;
  if (uniqueness > 0) {
    const int best = first;
    std::uint16_t far = 0xffff;
    for (int d = 0; d < nd; ++d) far = std::min(far, (d < best - 1 || d > best + 1) ? s[d] : std::uint16_t(0xffff));
    const std::uint32_t scale = std::uint32_t(100 - uniqueness);
    const std::uint32_t t = std::min<std::uint32_t>((std::uint32_t(least) * 100u + scale - 1) / scale, 0xffffu);
    ambiguous = far < t;
  }
  return first;
}

// The right image's winners on one row: for each right pixel xr, the d minimising S((xr + md + d), d),
// the smallest d on ties. Visiting x in ascending order meets the d of one xr in ascending order, so a
// strict comparison keeps the first (smallest) of equal costs.
inline void right_winners(const std::uint16_t* row, int w, int md, int nd, int lanes, std::uint16_t* best_cost, std::uint16_t* best_d) {
  for (int xr = 0; xr < w; ++xr) best_cost[xr] = 0xffff, best_d[xr] = 0;
  for (int x = md; x < w; ++x) {
    const std::uint16_t* s = row + std::size_t(x) * std::size_t(lanes);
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
