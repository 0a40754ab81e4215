// The OpenCL backend's op families: one maker per family in host/src/ops/families.hpp, each defined in
// its family's cl_<family>.cpp.
#include "../ops/families.hpp"
#include "cl_device.hpp"

namespace aquavis::opencl {

#define AQUAVIS_BACKEND_DEVICE ClDevice
AQUAVIS_DEFINE_OP_TABLE()

}  // namespace aquavis::opencl
