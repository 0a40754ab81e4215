// The checks every tracker applies to its initial box.
#pragma once
#include "aquavis/box.hpp"
#include "aquavis/image.hpp"

namespace aquavis {

// The part of `box` inside the frame. Throws Error(invalid_argument) when the box is not finite, has no
// area, or overlaps the frame by less than a pixel in either direction.
Box clip_initial_box(const Box& box, const ImageDesc& frame);
std::string describe(const Box& box);  // "x,y,w,h"

}  // namespace aquavis
