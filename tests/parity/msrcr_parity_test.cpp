// Every backend against the MSRCR reference, over odd sizes and padded strides. The contract
// (docs/numerics.md) is bit-exact: the reference pins every float operation and uses only correctly
// rounded ones (the logarithm is a table + polynomial), so output bytes, blurred planes and retinex
// values must be identical on every device.
#include <gtest/gtest.h>

#include <cstring>
#include <map>
#include <tuple>

#include "aquavis/device.hpp"
#include "aquavis/reference/msrcr.hpp"
#include "support/backends.hpp"
#include "support/test_images.hpp"
#include "aquavis/ops/msrcr.hpp"

using namespace aquavis;

namespace {

struct Config {
  const char* name;
  int width, height, channels;
  MsrcrParams params;
};

MsrcrParams with(std::vector<float> sigmas, bool gray = false, MsrcrOutput out = MsrcrOutput::balance) {
  MsrcrParams p;
  p.sigmas = std::move(sigmas);
  p.gray = gray;
  p.output = out;
  return p;
}

const std::vector<Config>& configs() {
  static const std::vector<Config> list = {
      {"1x1_colour", 1, 1, 3, with({5, 24, 48})},
      {"1x1_grey", 1, 1, 1, with({5, 24, 48})},
      {"13x7_colour", 13, 7, 3, with({5, 24, 48})},
      {"13x7_grey_input", 13, 7, 1, with({2, 9})},
      {"64x48_gray_path", 64, 48, 3, with({5, 24, 48}, true)},
      {"64x48_gain_offset", 64, 48, 3, with({5, 24, 48}, false, MsrcrOutput::gain_offset)},
      {"97x61_large_sigmas", 97, 61, 3, with({15, 80, 250})},
      {"641x481_colour", 641, 481, 3, with({5, 24, 48})},
  };
  return list;
}

struct Expected {
  HostImage output;
  reference::MsrcrIntermediates im;
};

const Expected& expected(const Config& c) {
  static std::map<std::string, Expected> cache;
  auto it = cache.find(c.name);
  if (it != cache.end()) return it->second;
  Expected e;
  const auto input = test::natural_image(c.width, c.height, c.channels, 1234);
  const auto plan = reference::plan_msrcr(c.params, c.width, c.height, c.channels);
  e.output = HostImage(ImageDesc{c.width, c.height, plan.out_channels, PixelFormat::u8});
  reference::msrcr(plan, input.view(), e.output.view(), &e.im);
  return cache.emplace(c.name, std::move(e)).first->second;
}

template <class T>
std::string compare(const std::vector<T>& got, const std::vector<T>& want, const char* what) {
  if (got.size() != want.size())
    return std::string(what) + ": size " + std::to_string(got.size()) + ", expected " + std::to_string(want.size());
  std::size_t differing = 0;
  double max_abs = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
    if (std::memcmp(&got[i], &want[i], sizeof(T)) != 0) {
      ++differing;
      max_abs = std::max(max_abs, std::abs(double(got[i]) - double(want[i])));
    }
  if (!differing) return {};
  return std::string(what) + ": " + std::to_string(differing) + " of " + std::to_string(got.size()) +
         " values differ, max abs " + std::to_string(max_abs);
}

class MsrcrParity : public testing::TestWithParam<std::tuple<test::DeviceCase, int>> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(MsrcrParity, BitExactAgainstReference) {
  const auto& [device_case, config_index] = GetParam();
  const Config& c = configs()[std::size_t(config_index)];
  AQV_OPEN_DEVICE_OR_SKIP(device, device_case);
  const Expected& want = expected(c);
  const auto input = test::natural_image(c.width, c.height, c.channels, 1234);
  // Padded host strides on both sides: uploads and downloads must honour them.
  const auto padded_in = test::padded_copy(input.view(), 5, 0xEE);
  auto padded_out = test::padded_copy(want.output.view(), 3, 0x11);
  std::fill(padded_out.bytes.begin(), padded_out.bytes.end(), std::uint8_t(0x11));

  auto msrcr = make_msrcr(*device, c.params, input.desc);
  auto src = device->create_image(msrcr->input_desc());
  auto dst = device->create_image(msrcr->output_desc());
  auto stream = device->create_stream();
  std::vector<float> blurred, retinex;
  std::vector<std::uint32_t> bounds;
  device->upload(*stream, padded_in.view(), *src);
  msrcr->enqueue(*stream, *src, *dst);
  device->download(*stream, *dst, padded_out.view());
  msrcr->enqueue_read_intermediates(*stream, blurred, retinex, bounds);
  stream->finish();

  const auto got = test::tight_copy(padded_out.view());
  const auto diff = test::level_diff(got.view(), want.output.view());
  EXPECT_EQ(diff.differing, 0u) << "output: " << diff.differing << " bytes differ, max " << diff.max_abs
                                << " levels, within 1 level: " << diff.share_within_one * 100 << " %";
  for (int y = 0; y < c.height; ++y)  // the padding of the caller's rows is left alone
    for (std::size_t i = want.output.desc.row_bytes(); i < padded_out.stride; ++i)
      ASSERT_EQ(padded_out.bytes[std::size_t(y) * padded_out.stride + i], 0x11);
  EXPECT_EQ(compare(blurred, want.im.blurred, "blurred planes"), "");
  EXPECT_EQ(compare(retinex, want.im.retinex, "retinex values"), "");
  EXPECT_EQ(compare(bounds, want.im.bounds, "balance bounds"), "");
  if (device->info().backend != Backend::cpu) {
    EXPECT_FALSE(stream->timings().empty()) << "no device timings";
  }
}

std::string name(const testing::TestParamInfo<std::tuple<test::DeviceCase, int>>& info) {
  return std::get<0>(info.param).label + "_" + configs()[std::size_t(std::get<1>(info.param))].name;
}

INSTANTIATE_TEST_SUITE_P(AllDevices, MsrcrParity,
                         testing::Combine(testing::ValuesIn(test::device_cases()),
                                          testing::Range(0, int(configs().size()))),
                         name);

}  // namespace
