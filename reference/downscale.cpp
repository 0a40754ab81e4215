#include "aquavis/reference/downscale.hpp"

#include <cstdint>
#include <string>

#include "aquavis/error.hpp"
#include "region_constants.h"

namespace aquavis::reference {

ImageDesc downscaled_desc(const ImageDesc& input, int factor) {
  if (factor < 1 || factor > AQV_DOWNSCALE_MAX_FACTOR)
    throw Error(ErrorKind::invalid_argument, "downscale factor must be in [1, " + std::to_string(AQV_DOWNSCALE_MAX_FACTOR) +
                                                 "], got " + std::to_string(factor));
  if (input.format != PixelFormat::u8) throw Error(ErrorKind::invalid_argument, "downscaling takes 8-bit images, got " + to_string(input));
  const ImageDesc out{input.width / factor, input.height / factor, input.channels, PixelFormat::u8};
  if (out.width < 1 || out.height < 1)
    throw Error(ErrorKind::invalid_argument, "downscaling " + to_string(input) + " by " + std::to_string(factor) + " leaves no pixels");
  return out;
}

void downscale_area(ConstImageView src, int factor, ImageView dst) {
  check_view(src, "downscale input");
  check_view(dst, "downscale output");
  const ImageDesc want = downscaled_desc(src.desc, factor);
  if (!(dst.desc == want))
    throw Error(ErrorKind::invalid_argument, "downscale output is " + to_string(dst.desc) + ", expected " + to_string(want));
  const int channels = src.desc.channels;
  const std::uint32_t count = std::uint32_t(factor * factor);
  for (int y = 0; y < want.height; ++y)
    for (int x = 0; x < want.width; ++x)
      for (int c = 0; c < channels; ++c) {
        std::uint32_t sum = 0;
        for (int dy = 0; dy < factor; ++dy) {
          const std::uint8_t* row = src.row(y * factor + dy);
          for (int dx = 0; dx < factor; ++dx) sum += row[(x * factor + dx) * channels + c];
        }
        dst.row(y)[x * channels + c] = std::uint8_t((sum + count / 2) / count);
      }
}

}  // namespace aquavis::reference
