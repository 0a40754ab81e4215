// The CPU backend's op families: one maker per family in host/src/ops/families.hpp, defined beside each
// family's code (cpu_msrcr.cpp, cpu_background.cpp, cpu_regions.cpp, cpu_downscale.cpp, cpu_fct.cpp,
// cpu_siam.cpp, cpu_stereo.cpp).
#include "../ops/families.hpp"
#include "aquavis/ops/stereo_matcher.hpp"
#include "cpu_device.hpp"

namespace aquavis::cpu {

#define AQUAVIS_BACKEND_DEVICE CpuDevice
// The stereo matcher is registered by hand until the Vulkan and OpenCL backends have it too (then it
// joins AQUAVIS_OP_FAMILIES); on those backends make_op reports that the family is missing.
AQUAVIS_OP_FAMILIES(AQUAVIS_DECLARE_OP_MAKER)
AQUAVIS_DECLARE_OP_MAKER(StereoMatcher)
const OpTable& op_table() {
  static const OpTable registered = [] {
    OpTable table;
    AQUAVIS_OP_FAMILIES(AQUAVIS_REGISTER_OP_MAKER)
    AQUAVIS_REGISTER_OP_MAKER(StereoMatcher)
    return table;
  }();
  return registered;
}

}  // namespace aquavis::cpu
