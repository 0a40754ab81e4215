// A CDnet sequence's own text and mask (cdnet::open_sequence): temporalROI.txt ("first last") is the
// input up to its first NUL byte, ROI.bmp the rest (absent when there is no NUL). The frames and ground
// truth are a fixed 3-frame folder in tmpfs, made once. Then the scoring eval detect does with the ROI.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "aquavis/cdnet.hpp"
#include "aquavis/error.hpp"
#include "aquavis/io.hpp"
#include "scratch_files.hpp"

namespace {

constexpr int kWidth = 8, kHeight = 6;

const std::filesystem::path& sequence_dir() {
  static const std::filesystem::path root = [] {
    const auto dir = aquavis::fuzz::scratch_dir() / "cdnet";
    std::filesystem::create_directories(dir / "input");
    std::filesystem::create_directories(dir / "groundtruth");
    for (int n = 1; n <= 3; ++n) {
      char in[32], gt[32];
      std::snprintf(in, sizeof in, "in%06d.png", n);
      std::snprintf(gt, sizeof gt, "gt%06d.png", n);
      cv::imwrite((dir / "input" / in).string(), cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(40 * n, 90, 160)));
      cv::Mat truth(kHeight, kWidth, CV_8UC1, cv::Scalar(0));
      truth(cv::Rect(2, 1, 3, 3)) = 255;
      truth.at<std::uint8_t>(0, 0) = 170;  // outside the ROI of the ground truth: not scored
      cv::imwrite((dir / "groundtruth" / gt).string(), truth);
    }
    return dir;
  }();
  return root;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& root = sequence_dir();
  const std::uint8_t* nul = std::find(data, data + size, std::uint8_t(0));
  aquavis::fuzz::write_scratch("cdnet/temporalROI.txt", data, std::size_t(nul - data));
  std::error_code ec;
  if (nul == data + size) std::filesystem::remove(root / "ROI.bmp", ec);
  else aquavis::fuzz::write_scratch("cdnet/ROI.bmp", nul + 1, std::size_t(data + size - nul - 1));
  try {
    const aquavis::cdnet::Sequence s = aquavis::cdnet::open_sequence(root);
    aquavis::cdnet::Counts counts;
    for (const auto& f : s.frames) {
      if (!f.scored) continue;
      const aquavis::HostImage truth = aquavis::io::read_mask(f.groundtruth);
      counts.add(truth.view(), truth.view(), s.roi.view());  // throws when the ROI's size is not the frames'
    }
    (void)aquavis::cdnet::mean_scores({counts});
  } catch (const aquavis::Error&) {
  }
  return 0;
}
