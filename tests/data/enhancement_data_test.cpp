// MSRCR on the real underwater images of $AQUAVIS_DATA/enhancement (skipped when AQUAVIS_DATA is unset):
// the reference reaches >= 35 dB against the exact-Gaussian MSRCR, and every backend equals the reference.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "aquavis/device.hpp"
#include "aquavis/enhancer.hpp"
#include "aquavis/io.hpp"
#include "aquavis/reference/msrcr.hpp"
#include "support/backends.hpp"
#include "support/exact_msrcr.hpp"
#include "support/test_images.hpp"

namespace fs = std::filesystem;
using namespace aquavis;

namespace {

// A sample of every set: enough to cover each camera and size without a long CI run.
std::vector<fs::path> images() {
  const char* root = std::getenv("AQUAVIS_DATA");
  if (!root) return {};
  std::vector<fs::path> out;
  const std::pair<const char*, std::size_t> sets[] = {{"enhancement/euvp_pairs/A", 8}, {"enhancement/u45/raw", 8},
                                                      {"enhancement/ruie_utts/pic_A/JPEGImages", 3}, {"enhancement/ruie_utts/pic_E/JPEGImages", 3},
                                                      {"enhancement/ufo120_samples/hr", 2}};
  for (const auto& [sub, count] : sets) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(root) / sub, ec))
      if (io::is_image_file(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    files.resize(std::min(files.size(), count));
    out.insert(out.end(), files.begin(), files.end());
  }
  return out;
}

HostImage load(const fs::path& p) {
  auto source = io::open_source(p);
  return std::move(source->next()->image);
}

TEST(EnhancementData, ReferenceReaches35dBAgainstExactGaussian) {
  const auto files = images();
  if (files.empty()) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  for (const std::vector<float>& sigmas : {std::vector<float>{5, 24, 48}, std::vector<float>{15, 80, 250}}) {
    double worst = 1e9;
    for (const auto& f : files) {
      const auto img = load(f);
      MsrcrParams p;
      p.sigmas = sigmas;
      const double db = test::psnr(reference::msrcr(p, img.view()).view(), test::exact_msrcr(p, img.view()).view());
      EXPECT_GE(db, 35.0) << f;
      worst = std::min(worst, db);
    }
    std::cout << "sigmas " << sigmas[0] << "," << sigmas[1] << "," << sigmas[2] << ": worst PSNR " << worst << " dB over "
              << files.size() << " images\n";
  }
}

class EnhancementDataParity : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(EnhancementDataParity, EveryBackendEqualsTheReferenceOnRealImages) {
  const auto files = images();
  if (files.empty()) GTEST_SKIP() << "AQUAVIS_DATA is not set";
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  for (const auto& f : files) {
    const auto img = load(f);
    MsrcrParams p;
    p.sigmas = {15, 80, 250};
    FrameEnhancer enhancer(*device, p);
    const auto got = enhancer.enhance(img.view());
    const auto want = reference::msrcr(p, img.view());
    EXPECT_EQ(got.bytes, want.bytes) << f;
  }
}

INSTANTIATE_TEST_SUITE_P(AllDevices, EnhancementDataParity, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
