// The checks every tracker applies to its initial box.
#pragma once
#include "aquavis/box.hpp"
#include "aquavis/image.hpp"

namespace aquavis {

// The part of `box` inside the frame. Throws Error(invalid_argument) when the box is not finite, has no
// area, overlaps the frame by less than a pixel in either direction, or covers the whole frame.
Box clip_initial_box(const Box& box, const ImageDesc& frame);
std::string describe(const Box& box);  // "x,y,w,h", e.g. "12.5,30,16,16" or "0,0,1e+09,1e+09"

}  // namespace aquavis
