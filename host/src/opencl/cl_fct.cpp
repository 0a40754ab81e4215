// FCT scoring on OpenCL: not implemented yet (issue 4 is in progress); asking for it is a clear error,
// never a silent fallback to another backend.
#include "cl_device.hpp"
namespace aquavis::opencl {
std::unique_ptr<FctScorer> create_fct_scorer(ClDevice&, const reference::fct::FrameSetup&, int) {
  throw Error(ErrorKind::backend_unavailable, "the FCT tracker is not implemented on the OpenCL backend yet");
}
}  // namespace aquavis::opencl
