// The box text of `track --init X,Y,W,H`: apart from the command, so that the fuzz target
// (fuzz/fuzz_init_box.cpp) runs the same parser.
#pragma once
#include <string>

#include "aquavis/box.hpp"

namespace aquavis::cli {

// "X,Y,W,H", four decimals. Throws Error(invalid_argument) naming the part that is not a number, or the
// text when it does not hold four. The box's own checks (finite, inside the frame) are clip_initial_box's.
Box parse_box(const std::string& text);

}  // namespace aquavis::cli
