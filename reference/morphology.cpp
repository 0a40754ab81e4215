#include "aquavis/reference/morphology.hpp"

#include <algorithm>

#include <string>

#include "aquavis/error.hpp"
#include "aquavis/region_params.hpp"

namespace aquavis::reference {
namespace {

template <bool Erode>
void filter3x3(ConstImageView src, ImageView dst) {
  check_view(src, "morphology input");
  check_view(dst, "morphology output");
  if (src.desc.channels != 1 || !(src.desc == dst.desc))
    throw Error(ErrorKind::invalid_argument, "morphology takes one-channel masks of one size, got " + to_string(src.desc) +
                                                 " -> " + to_string(dst.desc));
  const int w = src.desc.width, h = src.desc.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t v = Erode ? 255 : 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = y + dy, xx = x + dx;
          if (yy < 0 || yy >= h || xx < 0 || xx >= w) continue;
          const std::uint8_t s = src.row(yy)[xx];
          v = Erode ? std::min(v, s) : std::max(v, s);
        }
      dst.row(y)[x] = v;
    }
}

}  // namespace

void erode3x3(ConstImageView src, ImageView dst) { filter3x3<true>(src, dst); }
void dilate3x3(ConstImageView src, ImageView dst) { filter3x3<false>(src, dst); }

void apply_morphology(ImageView mask, std::string_view passes) {
  check_morphology(passes);
  if (passes.empty()) return;
  HostImage scratch(mask.desc);
  for (char pass : passes) {
    if (pass == 'e') erode3x3(mask, scratch.view());
    else dilate3x3(mask, scratch.view());
    for (int y = 0; y < mask.desc.height; ++y) std::copy_n(scratch.view().row(y), mask.desc.width, mask.row(y));
  }
}

}  // namespace aquavis::reference
