// TEMPORARY placeholder while the OpenCL backend is written; replaced by the real backend.
#include "../core/backends.hpp"
#include "aquavis/error.hpp"
namespace aquavis {
std::vector<DeviceInfo> opencl_devices() { throw Error(ErrorKind::backend_unavailable, "opencl backend not built yet"); }
std::unique_ptr<Device> open_opencl_device(int) { throw Error(ErrorKind::backend_unavailable, "opencl backend not built yet"); }
}
