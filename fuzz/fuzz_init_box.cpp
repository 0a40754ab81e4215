// The text of track --init X,Y,W,H (cli::parse_box) and the checks every tracker applies to it
// (clip_initial_box) on a 640x480 frame.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "aquavis/error.hpp"
#include "box_text.hpp"
#include "initial_box.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const aquavis::Box box = aquavis::cli::parse_box(text);
    const aquavis::Box clipped = aquavis::clip_initial_box(box, aquavis::ImageDesc{640, 480, 3, aquavis::PixelFormat::u8});
    // What a tracker is handed lies inside the frame, at least a pixel each way.
    if (!(clipped.x >= 0 && clipped.y >= 0 && clipped.w >= 1 && clipped.h >= 1 && clipped.x + clipped.w <= 640 &&
          clipped.y + clipped.h <= 480))
      std::abort();
  } catch (const aquavis::Error&) {
  }
  return 0;
}
