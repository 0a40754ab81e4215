// Image files as aquavis reads them (frame_io): a one-image input through io::open_source and next(),
// and, when it decodes, the same file as a --roi mask (io::read_mask). cv::imread takes a path, so the
// input is written to tmpfs as frame.png (OpenCV picks the decoder by the file's signature, not its
// extension). Every file must give an 8-bit 1- or 3-channel frame, or aquavis::Error.
#include <cstdint>
#include <cstdlib>

#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "scratch_files.hpp"

namespace {

void check_frame(const aquavis::HostImage& img) {
  const auto& d = img.desc;
  if (d.width <= 0 || d.height <= 0 || (d.channels != 1 && d.channels != 3) || d.format != aquavis::PixelFormat::u8 ||
      img.bytes.size() != d.row_bytes() * std::size_t(d.height))
    std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = aquavis::fuzz::write_scratch("frame.png", data, size);
  try {
    auto source = aquavis::io::open_source(file);
    const auto frame = source->next();
    if (!frame) std::abort();  // a one-image input delivers its image or throws
    check_frame(frame->image);
  } catch (const aquavis::Error&) {
    return 0;  // read_mask decodes the same way (io::read_image): it would throw the same, at the same cost
  }
  try {
    const aquavis::HostImage mask = aquavis::io::read_mask(file);
    check_frame(mask);
    if (mask.desc.channels != 1) std::abort();
    for (const std::uint8_t v : mask.bytes)
      if (v != 0 && v != 255) std::abort();
  } catch (const aquavis::Error&) {
  }
  return 0;
}
