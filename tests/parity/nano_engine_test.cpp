// The nano model on aquavis's kernels against the reference path, OpenCV DNN (docs/numerics.md, "The nano
// networks"), on every device, with the shipped model, on natural-looking crops: backbone features,
// class logits and distances within 1e-3 of the reference relative to each map's largest |value|, and
// the same best grid cell. Also the lowering's errors on graphs it does not support.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../../host/src/track/nano_model.hpp"
#include "../../host/src/track/onnx_graph.hpp"
#include "../../host/src/track/onnx_network.hpp"
#include "aquavis/error.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"

using namespace aquavis;

namespace {

constexpr double kFeatureTolerance = 1e-3;

double relative_error(const std::vector<float>& got, const std::vector<float>& want) {
  if (got.size() != want.size()) return INFINITY;
  double scale = 1e-30, worst = 0;
  for (float w : want) scale = std::max(scale, double(std::fabs(w)));
  for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::fabs(double(got[i]) - double(want[i])));
  return worst / scale;
}

// The grid cell of the largest target logit margin (channel 1 minus channel 0: the softmax's order).
std::size_t best_cell(const std::vector<float>& cls) {
  const std::size_t cells = cls.size() / 2;
  std::size_t best = 0;
  for (std::size_t i = 1; i < cells; ++i)
    if (cls[cells + i] - cls[i] > cls[cells + best] - cls[best]) best = i;
  return best;
}

class NanoEngineParity : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(NanoEngineParity, KernelsMatchOpenCvDnn) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const nano::ModelFiles files = nano::read_model_files({});
  auto reference = nano::make_opencv_engine(files);
  auto kernels = nano::make_kernel_engine(files, *device);
  EXPECT_NE(kernels->describe().find("24 conv2d, 6 squeeze-excite"), std::string::npos) << kernels->describe();
  for (std::uint32_t seed = 1; seed <= 2; ++seed) {
    const HostImage z = test::natural_image(nano::kExemplarSize, nano::kExemplarSize, 3, seed);
    const HostImage x = test::natural_image(nano::kInstanceSize, nano::kInstanceSize, 3, 10 + seed);
    EXPECT_LE(relative_error(kernels->backbone(z.view()), reference->backbone(z.view())), kFeatureTolerance) << "template features";
    EXPECT_LE(relative_error(kernels->backbone(x.view()), reference->backbone(x.view())), kFeatureTolerance) << "search features";
    reference->set_template(z.view());
    kernels->set_template(z.view());
    for (std::uint32_t frame = 0; frame < 2; ++frame) {
      const HostImage s = test::natural_image(nano::kInstanceSize, nano::kInstanceSize, 3, 100 * seed + frame);
      const nano::HeadOutput want = reference->track(s.view()), got = kernels->track(s.view());
      EXPECT_LE(relative_error(got.cls, want.cls), kFeatureTolerance) << "class logits, seed " << seed;
      EXPECT_LE(relative_error(got.loc, want.loc), kFeatureTolerance) << "distances, seed " << seed;
      EXPECT_EQ(best_cell(got.cls), best_cell(want.cls)) << "seed " << seed;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllDevices, NanoEngineParity, testing::ValuesIn(test::device_cases()), test::case_name);

TEST(NanoEngine, TrackBeforeTemplateIsAClearError) {
  auto device = open_device(Backend::cpu, 0);
  auto kernels = nano::make_kernel_engine(nano::read_model_files({}), *device);
  const HostImage x = test::natural_image(nano::kInstanceSize, nano::kInstanceSize, 3, 1);
  EXPECT_THROW(kernels->track(x.view()), Error);
}

TEST(OnnxLowering, BytesThatAreNoModelAreAClearError) {
  const std::vector<unsigned char> junk = {1, 2, 3, 4, 5};
  EXPECT_THROW(onnx::parse(junk, "junk"), Error);
}

TEST(OnnxLowering, AnUnsupportedNodeIsNamed) {
  onnx::Graph g;
  g.source = "test graph";
  g.inputs = {"x"};
  g.outputs = {"y"};
  onnx::Node n;
  n.name = "odd";
  n.op = "LSTM";
  n.inputs = {"x"};
  n.outputs = {"y"};
  g.nodes.push_back(n);
  auto device = open_device(Backend::cpu, 0);
  try {
    onnx::Network net(*device, g, {{"x", {1, 1, 4, 4}}});
    FAIL() << "lowered an LSTM";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'odd' (LSTM)"), std::string::npos) << e.what();
  }
}

TEST(OnnxLowering, AConvWithAFusedActivationAndResidual) {
  // y = relu(conv1x1(x)) + x on a 2-channel map: one conv2d step, its activation and residual fused.
  onnx::Graph g;
  g.source = "test graph";
  g.inputs = {"x"};
  g.outputs = {"y"};
  g.constants["w"] = {{2, 2, 1, 1}, {1, 0, 0, -1}, {}};
  g.constants["b"] = {{2}, {0.5f, 0.5f}, {}};
  onnx::Node conv{"c", "Conv", {"x", "w", "b"}, {"c_out"}, {}};
  onnx::Node relu{"r", "Relu", {"c_out"}, {"r_out"}, {}};
  onnx::Node add{"a", "Add", {"x", "r_out"}, {"y"}, {}};
  g.nodes = {conv, relu, add};
  auto device = open_device(Backend::cpu, 0);
  onnx::Network net(*device, g, {{"x", {1, 2, 1, 2}}});
  EXPECT_EQ(net.summary(), "1 conv2d, 0 squeeze-excite, 0 xcorr");
  auto stream = device->create_stream();
  const std::vector<float> x = {1, -2, 3, 4};
  device->upload_tensor(*stream, x.data(), net.input("x"));
  net.enqueue(*stream);
  std::vector<float> y(4);
  device->download_tensor(*stream, net.value("y"), y.data());
  stream->finish();
  // Channel 0: relu(x + 0.5) + x; channel 1: relu(-x + 0.5) + x.
  EXPECT_EQ(y, (std::vector<float>{1 + 1.5f, -2 + 0.0f, 3 + 0.0f, 4 + 0.0f}));
}

}  // namespace
