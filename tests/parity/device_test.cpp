// The device layer on every backend: enumeration, selection errors, explicit transfers with padded strides.
#include <gtest/gtest.h>

#include <cstring>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"
#include "aquavis/reference/msrcr.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"
#include "aquavis/ops/msrcr.hpp"

using namespace aquavis;

TEST(Devices, TheCpuBackendIsAlwaysThere) {
  const auto list = enumerate_devices(Backend::cpu);
  ASSERT_EQ(list.size(), 1u);
  EXPECT_TRUE(list[0].software);
  EXPECT_FALSE(list[0].name.empty());
}

TEST(Devices, EveryDeviceHasANameAndABackend) {
  std::vector<std::string> problems;
  const auto all = enumerate_devices(&problems);
  for (const auto& d : all) {
    EXPECT_FALSE(d.name.empty());
    EXPECT_FALSE(describe(d).empty());
    std::cout << describe(d) << "\n";
  }
  for (const auto& p : problems) std::cout << "(" << p << ")\n";
}

TEST(Devices, AMissingDeviceIsAClearError) {
  try {
    open_device(Backend::vulkan, 99);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::backend_unavailable);
    EXPECT_NE(std::string(e.what()).find("99"), std::string::npos) << e.what();
  }
  EXPECT_THROW(open_device(Backend::cpu, 1), Error);
}

TEST(Devices, BackendNamesRoundTrip) {
  for (Backend b : {Backend::cpu, Backend::vulkan, Backend::opencl}) EXPECT_EQ(parse_backend(to_string(b)), b);
  EXPECT_FALSE(parse_backend("cuda"));
}

class DeviceTransfers : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(DeviceTransfers, UploadThenDownloadReturnsTheSameBytesWithPaddedStrides) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  for (auto [w, h, c] : {std::tuple{1, 1, 1}, std::tuple{13, 7, 3}, std::tuple{641, 481, 3}, std::tuple{3, 5, 1}}) {
    const auto img = test::random_image(w, h, c, 99);
    const auto src = test::padded_copy(img.view(), 7, 0xAB);
    auto dst = test::padded_copy(img.view(), 5, 0x00);
    std::fill(dst.bytes.begin(), dst.bytes.end(), std::uint8_t(0x5A));
    auto image = device->create_image(img.desc);
    auto stream = device->create_stream();
    device->upload(*stream, src.view(), *image);
    device->download(*stream, *image, dst.view());
    stream->finish();
    const auto back = test::tight_copy(dst.view());
    EXPECT_EQ(back.bytes, img.bytes) << w << "x" << h << "x" << c;
    for (int y = 0; y < h; ++y)
      for (std::size_t i = img.desc.row_bytes(); i < dst.stride; ++i) ASSERT_EQ(dst.bytes[std::size_t(y) * dst.stride + i], 0x5A);
  }
}

TEST_P(DeviceTransfers, AnEmptyStreamSubmitsAndWaits) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto stream = device->create_stream();
  stream->finish(std::chrono::milliseconds(1000));
  stream->wait(std::chrono::milliseconds(10));
}

TEST_P(DeviceTransfers, AWaitThatExpiresIsATimeoutAndTheWorkStillCompletes) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const auto img = test::natural_image(641, 481, 3, 3);
  auto msrcr = make_msrcr(*device, MsrcrParams{}, img.desc);
  auto src = device->create_image(msrcr->input_desc());
  auto dst = device->create_image(msrcr->output_desc());
  HostImage out(msrcr->output_desc());
  auto stream = device->create_stream();
  device->upload(*stream, img.view(), *src);
  msrcr->enqueue(*stream, *src, *dst);
  device->download(*stream, *dst, out.view());
  stream->submit();
  bool timed_out = false;
  try {
    stream->wait(std::chrono::milliseconds(0));  // no device finishes this the moment it is submitted
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::timeout) << e.what();
    timed_out = true;
  }
  if (device->info().backend != Backend::cpu) {  // the CPU backend's stream is synchronous
    EXPECT_TRUE(timed_out) << "a zero timeout did not expire";
  }
  stream->wait(std::chrono::seconds(60));
  EXPECT_EQ(out.bytes, reference::msrcr(MsrcrParams{}, img.view()).bytes);
}

TEST_P(DeviceTransfers, MismatchedShapesAreRejected) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto image = device->create_image(ImageDesc{8, 8, 3, PixelFormat::u8});
  auto stream = device->create_stream();
  const auto wrong = test::random_image(8, 9, 3, 1);
  try {
    device->upload(*stream, wrong.view(), *image);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
  }
  auto msrcr = make_msrcr(*device, MsrcrParams{}, ImageDesc{8, 8, 3, PixelFormat::u8});
  auto small = device->create_image(ImageDesc{4, 4, 3, PixelFormat::u8});
  EXPECT_THROW(msrcr->enqueue(*stream, *small, *image), Error);
  EXPECT_THROW(make_msrcr(*device, MsrcrParams{}, ImageDesc{8, 8, 2, PixelFormat::u8}), Error);
  stream->finish();
}

TEST_P(DeviceTransfers, ImagesOfAnotherDeviceAreRejected) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto cpu = open_device(Backend::cpu, 0);
  if (device->info().backend == Backend::cpu) GTEST_SKIP() << "same backend";
  auto foreign = cpu->create_image(ImageDesc{8, 8, 3, PixelFormat::u8});
  auto stream = device->create_stream();
  const auto img = test::random_image(8, 8, 3, 1);
  EXPECT_THROW(device->upload(*stream, img.view(), *foreign), Error);
}

INSTANTIATE_TEST_SUITE_P(AllDevices, DeviceTransfers, testing::ValuesIn(test::device_cases()), test::case_name);
