#include "aquavis/reference/regions.hpp"

#include <numeric>

#include "aquavis/error.hpp"

namespace aquavis::reference {
namespace {

int find(std::vector<int>& parent, int a) {
  while (parent[std::size_t(a)] != a) {
    parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    a = parent[std::size_t(a)];
  }
  return a;
}

void unite(std::vector<int>& parent, int a, int b) {
  a = find(parent, a);
  b = find(parent, b);
  if (a == b) return;
  if (a < b) parent[std::size_t(b)] = a;  // the smaller provisional label (earlier in raster order) is the root
  else parent[std::size_t(a)] = b;
}

}  // namespace

std::vector<Region> connected_regions(ConstImageView mask, std::int64_t min_area, std::vector<int>* labels_out) {
  check_view(mask, "region mask");
  if (mask.desc.channels != 1) throw Error(ErrorKind::invalid_argument, "regions need a one-channel mask, got " + to_string(mask.desc));
  const int w = mask.desc.width, h = mask.desc.height;
  std::vector<int> label(std::size_t(w) * std::size_t(h), 0);
  std::vector<int> parent{0};
  // Pass 1: provisional labels from the already-visited neighbours (W, NW, N, NE).
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (mask.row(y)[x] != 255) continue;
      int mine = 0;
      const int nx[4] = {x - 1, x - 1, x, x + 1}, ny[4] = {y, y - 1, y - 1, y - 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || nx[k] >= w || ny[k] < 0) continue;
        const int l = label[std::size_t(ny[k]) * std::size_t(w) + std::size_t(nx[k])];
        if (!l) continue;
        if (!mine) mine = l;
        else unite(parent, mine, l);
      }
      if (!mine) {
        mine = int(parent.size());
        parent.push_back(mine);
      }
      label[std::size_t(y) * std::size_t(w) + std::size_t(x)] = mine;
    }
  // Pass 2: roots in raster order of first appearance become 1, 2, ...; accumulate statistics.
  std::vector<int> canonical(parent.size(), 0);
  std::vector<Region> regions;
  struct Sums { std::int64_t area = 0; double sx = 0, sy = 0; int x0, y0, x1, y1; };
  std::vector<Sums> sums;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int& l = label[std::size_t(y) * std::size_t(w) + std::size_t(x)];
      if (!l) continue;
      const int root = find(parent, l);
      if (!canonical[std::size_t(root)]) {
        canonical[std::size_t(root)] = int(sums.size()) + 1;
        sums.push_back({0, 0, 0, x, y, x, y});
      }
      l = canonical[std::size_t(root)];
      Sums& s = sums[std::size_t(l - 1)];
      ++s.area;
      s.sx += x;
      s.sy += y;
      s.x0 = std::min(s.x0, x);
      s.x1 = std::max(s.x1, x);
      s.y0 = std::min(s.y0, y);
      s.y1 = std::max(s.y1, y);
    }
  std::vector<int> kept(sums.size() + 1, 0);
  for (std::size_t i = 0; i < sums.size(); ++i) {
    const Sums& s = sums[i];
    if (s.area < min_area) continue;
    Region r;
    r.label = int(regions.size()) + 1;
    r.area = s.area;
    r.box = {double(s.x0), double(s.y0), double(s.x1 - s.x0 + 1), double(s.y1 - s.y0 + 1)};
    r.cx = s.sx / double(s.area);
    r.cy = s.sy / double(s.area);
    kept[i + 1] = r.label;
    regions.push_back(r);
  }
  if (labels_out) {
    for (int& l : label) l = kept[std::size_t(l)];
    *labels_out = std::move(label);
  }
  return regions;
}

std::int64_t drop_small_regions(ImageView mask, std::int64_t min_area) {
  std::vector<int> labels;
  connected_regions(mask, min_area, &labels);  // label 0: background, or a region below min_area
  const int w = mask.desc.width, h = mask.desc.height;
  std::int64_t cleared = 0;
  for (int y = 0; y < h; ++y) {
    std::uint8_t* row = mask.row(y);
    const int* label = labels.data() + std::size_t(y) * std::size_t(w);
    for (int x = 0; x < w; ++x)
      if (row[x] == 255 && label[x] == 0) {
        row[x] = 0;
        ++cleared;
      }
  }
  return cleared;
}

const Region* largest_region(const std::vector<Region>& regions) {
  const Region* best = nullptr;
  for (const auto& r : regions)
    if (!best || r.area > best->area) best = &r;
  return best;
}

}  // namespace aquavis::reference
