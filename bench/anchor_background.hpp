// What the gmm and detect stages share: their OpenCV anchors -- bgsegm MOG (K = 4) and MOG2 on the CPU,
// and MOG2 on OpenCV's OpenCL path (UMat) -- optionally followed by the detect stage's post-processing
// done the OpenCV way, and the loop over sizes and grey/colour frames of the synthetic scene.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "aquavis/bench/bench.hpp"
#include "stages.hpp"

namespace aquavis::bench {

inline const char* variant_name(int channels) { return channels == 1 ? "grey" : "colour"; }

// OpenCV's OpenCL path takes GPUs only unless OPENCV_OPENCL_DEVICE says otherwise. When it is unset and
// the machine's OpenCL devices are all CPU ones (PoCL), this points OpenCV at them (and says so), so that
// the MOG2 OpenCL anchor runs on the device aquavis's opencl rows use. Call before OpenCV touches OpenCL.
void point_opencv_at_cpu_opencl(const StageContext& ctx);

enum class BackgroundAnchor { mog, mog2, mog2_opencl };
const char* anchor_impl(BackgroundAnchor anchor);  // "opencv_bgsegm_mog", "opencv_mog2", "opencv_mog2_ocl"

// The anchor's apply() per frame, and with `post_process` the mask's 3x3 opening (morphologyEx) and
// connectedComponentsWithStats, as a user of OpenCV would write the detect stage. `frames` must outlive
// the job. Throws Error(backend_unavailable) for mog2_opencl when OpenCV has no OpenCL device.
std::unique_ptr<FrameJob> background_anchor_job(const std::vector<cv::Mat>& frames, BackgroundAnchor anchor,
                                                bool post_process);
// The row identity of an anchor (its device: OpenCV's CPU or its OpenCL device).
BenchRow background_anchor_row(const char* stage, BackgroundAnchor anchor, int width, int height, int channels);

// The device job of a stage on the scene's frames (kept alive by the maker).
using BackgroundJobMaker = DeviceJobMaker (*)(std::shared_ptr<const std::vector<cv::Mat>> frames);

// A whole stage over the sizes, grey and colour: the three anchors (skipped with a line when absent),
// then the job on every device (a failing device is skipped with a line).
std::vector<BenchRow> run_background_stage(const StageContext& ctx, const char* stage, bool post_process,
                                           BackgroundJobMaker device_job);

// The setup probe's job: `device_job` on colour frames of the scene at one size.
SetupJob background_setup_job(int width, int height, BackgroundJobMaker device_job);

}  // namespace aquavis::bench
