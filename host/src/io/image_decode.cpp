#include "image_decode.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>

#include "aquavis/error.hpp"

namespace aquavis::io {
namespace {

struct DeclaredSize {
  std::int64_t width = 0, height = 0;
};

std::uint32_t big_endian32(const unsigned char* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | std::uint32_t(p[3]);
}

std::int32_t little_endian32(const unsigned char* p) {
  return std::int32_t(std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24);
}

// The size a PNG's IHDR or a BMP's info header declares; nullopt for other formats (only for messages).
std::optional<DeclaredSize> declared_size(const std::filesystem::path& file) {
  unsigned char h[26] = {};
  std::ifstream in(file, std::ios::binary);
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const std::streamsize n = in.gcount();
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 24 && std::equal(png, png + 8, h)) return DeclaredSize{big_endian32(h + 16), big_endian32(h + 20)};
  if (n >= 26 && h[0] == 'B' && h[1] == 'M') {
    const std::int64_t height = little_endian32(h + 22);  // negative: stored top-down
    return DeclaredSize{little_endian32(h + 18), height < 0 ? -height : height};
  }
  return std::nullopt;
}

// The formats aquavis reads (is_image_file's extensions), by signature: OpenCV picks its decoder by the
// bytes, not the name, so without this a file named .png holding OpenEXR, JPEG 2000, Radiance HDR or Sun
// raster data reaches those decoders too. fuzz_image_decode found an OpenEXR header whose attribute
// sizes kept OpenEXR 3.1 allocating for over 10 s (corpus/image_decode/finding-exr-*).
bool is_aquavis_format(const std::filesystem::path& file) {
  unsigned char h[132] = {};
  std::ifstream in(file, std::ios::binary);
  in.read(reinterpret_cast<char*>(h), sizeof h);
  const std::streamsize n = in.gcount();
  const auto starts = [&](std::initializer_list<unsigned char> sig, std::size_t at = 0) {
    return std::size_t(n) >= at + sig.size() && std::equal(sig.begin(), sig.end(), h + at);
  };
  // OpenCV takes the first decoder whose signature matches; when the one these bytes name refuses them
  // ("P6" and a NUL), DICOM's ("DICM" at 128) is the one that looks past the start: GDCM 3.0 then
  // aborts on an assert() (found by fuzz_image_decode, corpus/image_decode/finding-dicom-after-p6).
  if (starts({'D', 'I', 'C', 'M'}, 128)) return false;
  return starts({0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}) || starts({0xff, 0xd8, 0xff}) || starts({'B', 'M'}) ||
         starts({'I', 'I', '*', 0}) || starts({'M', 'M', 0, '*'}) || (starts({'R', 'I', 'F', 'F'}) && starts({'W', 'E', 'B', 'P'}, 8)) ||
         (n >= 2 && h[0] == 'P' && h[1] >= '1' && h[1] <= '6');  // PBM, PGM, PPM (plain and raw)
}

// OpenCV's decoder limits (loadsave.cpp): OPENCV_IO_MAX_IMAGE_PIXELS, default 2^30, and 2^20 per side.
std::string opencv_limits() {
  const char* env = std::getenv("OPENCV_IO_MAX_IMAGE_PIXELS");
  const std::string pixels = env && *env ? std::string(env) : std::to_string(1ull << 30);
  return "OpenCV decodes at most " + pixels + " pixels (OPENCV_IO_MAX_IMAGE_PIXELS) and " + std::to_string(1 << 20) +
         " pixels per side";
}

}  // namespace

cv::Mat decode_image_file(const std::filesystem::path& file, int flags) {
  if (!is_aquavis_format(file)) return {};
  try {
    return cv::imread(file.string(), flags);
  } catch (const cv::Exception& e) {
    if (e.err.find("CV_IO_MAX_IMAGE") != std::string::npos) {
      const auto size = declared_size(file);
      const std::string declared =
          size ? "its header declares " + std::to_string(size->width) + "x" + std::to_string(size->height) + " (" +
                     std::to_string(size->width * size->height) + " pixels)"
               : "its header declares a size over the limit";
      throw Error(ErrorKind::io, file.string() + ": the image is too large to decode: " + declared + "; " + opencv_limits());
    }
    throw Error(ErrorKind::io, file.string() + ": cannot decode the image: " + e.err);
  }
}

}  // namespace aquavis::io
