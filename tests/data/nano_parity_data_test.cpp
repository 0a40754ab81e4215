// The nano model on aquavis's kernels against OpenCV DNN (path 1, the reference) on the tracking
// sequences of $AQUAVIS_DATA/tracking (skipped when unset), on every device: for every 10th frame, the
// search crop around the true box, with the template from the first frame. Requires (docs/numerics.md,
// "The nano networks"): backbone features within 1e-3 of the reference relative to their largest |value|
// on every frame, and the same best grid cell on >= 99 % of the frames. Prints the worst error and the
// agreement per device.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "../../host/src/track/nano_model.hpp"
#include "aquavis/io.hpp"
#include "aquavis/otb.hpp"
#include "support/backends.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

constexpr int kEvery = 10;
constexpr double kFeatureTolerance = 1e-3, kMinAgreement = 0.99;

struct Crops {
  HostImage templ;
  std::vector<HostImage> searches;
};

// A square crop of side `side` around (cx, cy), resized to `size`, the frame's mean colour outside it: the
// tracker's crop in spirit (the exact crop does not matter, both engines get the same pixels).
HostImage crop(const HostImage& frame, double cx, double cy, double side, int size) {
  const cv::Mat m(frame.desc.height, frame.desc.width, CV_8UC(frame.desc.channels), const_cast<std::uint8_t*>(frame.bytes.data()));
  cv::Mat bgr;
  if (frame.desc.channels == 1) cv::cvtColor(m, bgr, cv::COLOR_GRAY2BGR);
  else bgr = m;
  const double scale = size / side;
  const cv::Matx23d warp(scale, 0, size / 2.0 - scale * cx, 0, scale, size / 2.0 - scale * cy);
  HostImage out(ImageDesc{size, size, 3, PixelFormat::u8});
  cv::Mat dst(size, size, CV_8UC3, out.bytes.data());
  cv::warpAffine(bgr, dst, warp, dst.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::mean(bgr));
  return out;
}

double template_side(const Box& b) {
  const double p = 0.5 * (b.w + b.h);
  return std::sqrt((b.w + p) * (b.h + p));
}

std::vector<Crops> load(const fs::path& root) {
  std::vector<fs::path> dirs;
  for (const fs::directory_entry& e : fs::directory_iterator(root))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  std::vector<Crops> out;
  for (const fs::path& d : dirs) {
    const otb::Sequence seq = otb::open_sequence(d);
    auto source = io::open_source(seq.root);
    Crops c;
    for (std::size_t i = 0; i < seq.truth.size(); ++i) {
      auto frame = source->next();
      if (!frame) break;
      if (i % kEvery != 0 || !seq.truth[i]) continue;
      const Box& b = *seq.truth[i];
      const double s_z = template_side(i == 0 ? b : *seq.truth[0]);
      if (i == 0) c.templ = crop(frame->image, b.cx(), b.cy(), s_z, nano::kExemplarSize);
      c.searches.push_back(crop(frame->image, b.cx(), b.cy(), s_z * nano::kInstanceSize / nano::kExemplarSize, nano::kInstanceSize));
    }
    out.push_back(std::move(c));
  }
  return out;
}

const std::vector<Crops>& crops() {
  static const std::vector<Crops> all = load(fs::path(std::getenv("AQUAVIS_DATA")) / "tracking");
  return all;
}

double relative_error(const std::vector<float>& got, const std::vector<float>& want) {
  double scale = 1e-30, worst = 0;
  for (float w : want) scale = std::max(scale, double(std::fabs(w)));
  for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::fabs(double(got[i]) - double(want[i])));
  return worst / scale;
}

std::size_t best_cell(const std::vector<float>& cls) {
  const std::size_t cells = cls.size() / 2;
  std::size_t best = 0;
  for (std::size_t i = 1; i < cells; ++i)
    if (cls[cells + i] - cls[i] > cls[cells + best] - cls[best]) best = i;
  return best;
}

class NanoParityData : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void SetUp() override {
    if (!std::getenv("AQUAVIS_DATA")) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  }
};

TEST_P(NanoParityData, KernelsAgreeWithOpenCvDnnOnTheSharedSequences) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const nano::ModelFiles files = nano::read_model_files({});
  auto reference = nano::make_opencv_engine(files);
  auto kernels = nano::make_kernel_engine(files, *device);
  double worst_features = 0, worst_logits = 0;
  std::size_t frames = 0, agree = 0;
  for (const Crops& c : crops()) {
    if (c.searches.empty()) continue;
    reference->set_template(c.templ.view());
    kernels->set_template(c.templ.view());
    for (const HostImage& s : c.searches) {
      worst_features = std::max(worst_features, relative_error(kernels->backbone(s.view()), reference->backbone(s.view())));
      const nano::HeadOutput want = reference->track(s.view()), got = kernels->track(s.view());
      worst_logits = std::max(worst_logits, relative_error(got.cls, want.cls));
      agree += best_cell(got.cls) == best_cell(want.cls);
      ++frames;
    }
  }
  ASSERT_GT(frames, 0u);
  const double share = double(agree) / double(frames);
  std::cout << GetParam().label << ": " << frames << " frames, worst feature error " << worst_features << ", worst logit error "
            << worst_logits << ", best cell agrees on " << 100 * share << " %\n";
  EXPECT_LE(worst_features, kFeatureTolerance);
  EXPECT_GE(share, kMinAgreement);
}

INSTANTIATE_TEST_SUITE_P(AllDevices, NanoParityData, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
