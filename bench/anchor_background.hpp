// What the gmm and detect stages share: their frames (the synthetic underwater scene, grey or colour)
// and their OpenCV anchors -- bgsegm MOG (K = 4) and MOG2 on the CPU, and MOG2 on OpenCV's OpenCL path
// (UMat) -- optionally followed by the detect stage's post-processing done the OpenCV way.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "aquavis/bench/bench.hpp"
#include "stages.hpp"

namespace aquavis::bench {

// 32 frames cycled by the stages: the model keeps matching, replacing and sorting components.
std::vector<cv::Mat> background_frames(int width, int height, int channels);
inline const char* variant_name(int channels) { return channels == 1 ? "grey" : "colour"; }

// OpenCV's OpenCL path takes GPUs only unless OPENCV_OPENCL_DEVICE says otherwise. When it is unset and
// the machine's OpenCL devices are all CPU ones (PoCL), this points OpenCV at them (and says so), so that
// the MOG2 OpenCL anchor runs on the device aquavis's opencl rows use. Call before OpenCV touches OpenCL.
void point_opencv_at_cpu_opencl(const StageContext& ctx);

enum class BackgroundAnchor { mog, mog2, mog2_opencl };
const char* anchor_impl(BackgroundAnchor anchor);  // "opencv_bgsegm_mog", "opencv_mog2", "opencv_mog2_ocl"

// One row of `stage`: the anchor's apply() per frame, and with `post_process` the mask's 3x3 opening
// (morphologyEx) and connectedComponentsWithStats, as a user of OpenCV would write the detect stage.
// Throws Error(backend_unavailable) for mog2_opencl when OpenCV has no OpenCL device.
BenchRow bench_background_anchor(const StageContext& ctx, const char* stage, const std::vector<cv::Mat>& frames,
                                 BackgroundAnchor anchor, bool post_process);

// A whole stage over the sizes, grey and colour: the three anchors (skipped with a line when absent),
// then `device_row` for every device (a failing device is skipped with a line).
using BackgroundDeviceRow = BenchRow (*)(const StageContext&, const BenchDevice&, const std::vector<cv::Mat>& frames);
std::vector<BenchRow> run_background_stage(const StageContext& ctx, const char* stage, bool post_process,
                                           BackgroundDeviceRow device_row);

}  // namespace aquavis::bench
