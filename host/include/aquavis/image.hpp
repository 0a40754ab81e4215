// Plain image descriptions and host views, shared by the reference, the host library and the tools.
// Channel order is OpenCV's: 1 = grey, 3 = B,G,R.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace aquavis {

enum class PixelFormat { u8, f32, s16 };

inline std::size_t bytes_per_sample(PixelFormat f) { return f == PixelFormat::u8 ? 1 : f == PixelFormat::s16 ? 2 : 4; }

struct ImageDesc {
  int width = 0;
  int height = 0;
  int channels = 1;
  PixelFormat format = PixelFormat::u8;

  std::size_t row_bytes() const { return std::size_t(width) * std::size_t(channels) * bytes_per_sample(format); }
  std::size_t bytes() const { return row_bytes() * std::size_t(height); }
  std::size_t pixels() const { return std::size_t(width) * std::size_t(height); }
  bool operator==(const ImageDesc&) const = default;
};

std::string to_string(const ImageDesc& desc);

// A host image the caller owns; rows may be padded (stride_bytes >= desc.row_bytes()).
struct ConstImageView {
  const std::uint8_t* data = nullptr;
  ImageDesc desc;
  std::size_t stride_bytes = 0;
  const std::uint8_t* row(int y) const { return data + std::size_t(y) * stride_bytes; }
};

struct ImageView {
  std::uint8_t* data = nullptr;
  ImageDesc desc;
  std::size_t stride_bytes = 0;
  std::uint8_t* row(int y) const { return data + std::size_t(y) * stride_bytes; }
  operator ConstImageView() const { return {data, desc, stride_bytes}; }
};

// An owning, tightly packed host image.
struct HostImage {
  ImageDesc desc;
  std::vector<std::uint8_t> bytes;

  HostImage() = default;
  explicit HostImage(const ImageDesc& d) : desc(d), bytes(d.bytes()) {}
  ImageView view() { return {bytes.data(), desc, desc.row_bytes()}; }
  ConstImageView view() const { return {bytes.data(), desc, desc.row_bytes()}; }
};

// Throws aquavis::Error(invalid_argument) naming `what` when the view is empty, null or badly strided.
// Throws Error(invalid_argument) naming `what` for an empty size or an unsupported channel count.
void check_desc(const ImageDesc& desc, const char* what);
void check_view(const ConstImageView& view, const char* what);

}  // namespace aquavis
