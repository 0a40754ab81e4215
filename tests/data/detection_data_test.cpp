// Background models on CDnet highway ($AQUAVIS_DATA/detection/highway_dev; skipped when unset): scores
// with the CDnet rules, and the GMM must beat the single Gaussian on PWC (the amphibious-robot paper's claim).
#include <gtest/gtest.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "aquavis/cdnet.hpp"
#include "aquavis/detector.hpp"
#include "aquavis/device.hpp"
#include "aquavis/io.hpp"
#include "aquavis/reference/background.hpp"
#include "aquavis/reference/morphology.hpp"
#include "support/backends.hpp"
#include "aquavis/ops/background_model.hpp"

using namespace aquavis;

namespace {

HostImage read_grey(const std::filesystem::path& p) {
  const cv::Mat m = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
  HostImage img(ImageDesc{m.cols, m.rows, 1, PixelFormat::u8});
  for (int y = 0; y < m.rows; ++y) std::copy_n(m.ptr<std::uint8_t>(y), m.cols, img.bytes.data() + std::size_t(y) * m.cols);
  return img;
}

// Scores the detector (the real path: model, morphology and regions on the device) with `params`.
cdnet::Counts score(const cdnet::Sequence& seq, const DetectorParams& params, int channels) {
  auto device = open_device(Backend::cpu, 0);
  Detector detector(*device, params);
  cdnet::Counts counts;
  for (const cdnet::Frame& f : seq.frames) {
    HostImage img = channels == 1 ? read_grey(f.input) : std::move(io::open_source(f.input)->next()->image);
    const Detection d = detector.detect(img.view());
    if (!f.scored) continue;
    EXPECT_FALSE(d.global_change) << "frame " << f.number;
    counts.add(full_frame_mask(d, img.desc).view(), read_grey(f.groundtruth).view(), seq.roi.view());
  }
  return counts;
}

// The bar: F >= 0.88 with the documented defaults (OpenCV on the same frames: MOG 0.59, MOG2 0.70
// in colour, KNN 0.87), and GMM better than GBM on PWC.
TEST(DetectionData, GmmWithDefaultsReachesF088AndBeatsTheSingleGaussianOnHighway) {
  const char* root = std::getenv("AQUAVIS_DATA");
  if (!root) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  const auto seq = cdnet::open_sequence(std::filesystem::path(root) / "detection/highway_dev");
  DetectorParams gmm, gbm;
  gbm.background.method = BackgroundMethod::gbm;
  const auto g = score(seq, gmm, 3), s = score(seq, gbm, 3);
  for (const auto& [name, c] : {std::pair{"gmm", g}, std::pair{"gbm", s}})
    std::cout << name << " colour, detector defaults: recall " << c.recall() << " precision " << c.precision() << " F " << c.f_measure()
              << " PWC " << c.pwc() << "\n";
  RecordProperty("gmm_f_measure", std::to_string(g.f_measure()));
  EXPECT_GE(g.f_measure(), 0.88);
  EXPECT_LT(g.pwc(), s.pwc());
}

// The idle mode: the same sequence detected at half resolution (160x120, the earlier prototype's size),
// the masks scaled back to full size for scoring.
TEST(DetectionData, HalfResolutionIdleModeStillDetectsOnHighway) {
  const char* root = std::getenv("AQUAVIS_DATA");
  if (!root) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  const auto seq = cdnet::open_sequence(std::filesystem::path(root) / "detection/highway_dev");
  DetectorParams idle;
  idle.downscale = 2;
  const auto c = score(seq, idle, 3);
  std::cout << "gmm colour at 1/2 resolution: recall " << c.recall() << " precision " << c.precision() << " F "
            << c.f_measure() << " PWC " << c.pwc() << "\n";
  RecordProperty("gmm_half_f_measure", std::to_string(c.f_measure()));
  EXPECT_GE(c.f_measure(), 0.85);  // measured 0.869 (full resolution: 0.883)
}

// Real frames through every device: 120 highway frames, colour; the model's masks and final state, and the
// whole detector's masks and regions, equal to the reference.
class DetectionDataParity : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(DetectionDataParity, EveryBackendEqualsTheReferenceOnRealFrames) {
  const char* root = std::getenv("AQUAVIS_DATA");
  if (!root) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const auto seq = cdnet::open_sequence(std::filesystem::path(root) / "detection/highway_dev");
  const BackgroundParams params;
  const DetectorParams detector_params;  // the defaults: "ed" morphology, min area 20
  Detector detector(*device, detector_params);
  std::unique_ptr<BackgroundModel> model;
  std::unique_ptr<DeviceImage> frame, mask;
  reference::BackgroundState want;
  auto stream = device->create_stream();
  for (std::size_t i = 0; i < 120; ++i) {
    const HostImage img = std::move(io::open_source(seq.frames[i].input)->next()->image);
    if (!model) {
      model = make_background_model(*device, params, img.desc);
      frame = device->create_image(img.desc);
      mask = device->create_image(ImageDesc{img.desc.width, img.desc.height, 1, PixelFormat::u8});
      want = reference::make_background_state(params, img.desc);
    }
    HostImage got(mask->desc()), expected(mask->desc());
    reference::background_update(params, want, img.view(), expected.view());
    device->upload(*stream, img.view(), *frame);
    model->enqueue(*stream, *frame, *mask);
    device->download(*stream, *mask, got.view());
    stream->finish();
    ASSERT_EQ(got.bytes, expected.bytes) << "mask of frame " << i + 1;
    // The whole detector: the reference's morphology and regions of the same mask.
    const Detection d = detector.detect(img.view());
    reference::apply_morphology(expected.view(), detector_params.regions.morphology);
    ASSERT_EQ(d.mask.bytes, expected.bytes) << "detector mask of frame " << i + 1;
    const auto regions = reference::connected_regions(expected.view(), detector_params.regions.min_area);
    ASSERT_EQ(d.regions.size(), regions.size()) << "frame " << i + 1;
    for (std::size_t r = 0; r < regions.size(); ++r) {
      EXPECT_EQ(d.regions[r].area, regions[r].area);
      EXPECT_EQ(d.regions[r].box, regions[r].box);
      EXPECT_EQ(d.regions[r].cx, regions[r].cx);
      EXPECT_EQ(d.regions[r].cy, regions[r].cy);
    }
  }
  reference::BackgroundState got_state;
  model->enqueue_read_state(*stream, got_state);
  stream->finish();
  EXPECT_EQ(got_state.weight, want.weight);
  EXPECT_EQ(got_state.variance, want.variance);
  EXPECT_EQ(got_state.mean, want.mean);
}

INSTANTIATE_TEST_SUITE_P(AllDevices, DetectionDataParity, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
