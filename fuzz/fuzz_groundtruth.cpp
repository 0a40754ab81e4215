// OTB ground truth (groundtruth_rect.txt: x,y,w,h rows) and VOT's (groundtruth.txt: 8-value polygons),
// through otb::parse_groundtruth (read_groundtruth's text entry point), then what eval track does with
// the rows: OTB's scores and VOT's reset protocol and scores, with the truth as the tracker.
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include "aquavis/error.hpp"
#include "aquavis/otb.hpp"
#include "aquavis/vot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::optional<aquavis::Box>> truth;
  try {
    truth = aquavis::otb::parse_groundtruth(std::string_view(reinterpret_cast<const char*>(data), size), "groundtruth.txt");
  } catch (const aquavis::Error&) {
    return 0;
  }
  (void)aquavis::otb::score(truth, truth);
  try {
    const auto run = aquavis::vot::run(
        truth, [](std::size_t, const aquavis::Box&) {}, [&](std::size_t i) { return truth[i]; });
    (void)aquavis::vot::score(run);
  } catch (const aquavis::Error&) {
    // no annotated frame: vot::run's documented error
  }
  return 0;
}
