// The CPU backend's op families: one maker per family in host/src/ops/families.hpp, defined beside each
// family's code (cpu_msrcr.cpp, cpu_background.cpp, cpu_regions.cpp, cpu_downscale.cpp, cpu_fct.cpp,
// cpu_siam.cpp, cpu_stereo.cpp).
#include "../ops/families.hpp"
#include "cpu_device.hpp"

namespace aquavis::cpu {

#define AQUAVIS_BACKEND_DEVICE CpuDevice
AQUAVIS_DEFINE_OP_TABLE()

}  // namespace aquavis::cpu
