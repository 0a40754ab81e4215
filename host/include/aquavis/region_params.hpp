// Parameters of the post-processing of a foreground mask: 3x3 morphology, then connected regions.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

namespace aquavis {

struct RegionParams {
  // The 3x3 binary morphology passes, in order: 'e' erodes, 'd' dilates ("ed" is an opening, "de" a
  // closing, "" none); at most AQV_MORPH_MAX_PASSES (16).
  std::string morphology = "ed";
  std::int64_t min_area = 20;  // regions (8-connected) smaller than this many pixels are dropped
  // Also clear the dropped regions from the mask: after labelling, every 255 pixel of a region with
  // area < min_area becomes 0, so the mask that comes back holds only the regions of the list (other
  // values, such as a shadow label 127, stay). false: the mask keeps every region, dropped ones included.
  bool mask_min_area = false;

  bool operator==(const RegionParams&) const = default;
};

// Throws Error(invalid_argument) naming the offending parameter.
void validate(const RegionParams& params);
// Throws Error(invalid_argument) unless `passes` is at most AQV_MORPH_MAX_PASSES of 'e' and 'd'.
void check_morphology(std::string_view passes);

}  // namespace aquavis
