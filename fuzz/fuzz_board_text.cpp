// The text of calibrate --board COLUMNSxROWS (parse_board), with a square size from the input's first byte.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "aquavis/error.hpp"
#include "aquavis/stereo_calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const double square = (double(data[0]) - 16.0) / 8.0;  // negative, zero and positive sizes
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    const aquavis::ChessboardSpec b = aquavis::parse_board(text, square);
    if (b.columns < 2 || b.rows < 2 || b.columns > 64 || b.rows > 64 || !(b.square > 0)) std::abort();
  } catch (const aquavis::Error&) {
  }
  return 0;
}
