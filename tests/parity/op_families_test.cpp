// Issue 14's device layer on every backend: every op family is registered, a spec is checked once before
// any backend sees it, a backend without a family is a clear error, the transfers' checks hold on every
// backend, and what used to come from the environment comes from DeviceOptions (threads, cache folder,
// the log sink).
#include <gtest/gtest.h>

#include <cstdlib>
#include <mutex>
#include <string>
#include <vector>

#include "../../host/src/ops/families.hpp"
#include "aquavis/error.hpp"
#include "support/backends.hpp"

using namespace aquavis;

namespace {

class OpFamilies : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void TearDown() override { test::expect_no_validation_messages(); }
};

TEST_P(OpFamilies, EveryFamilyHasAMakerOnEveryBackend) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  const OpTable& table = device->op_table();
#define AQV_EXPECT_MAKER(Op) EXPECT_NE(table.find<Op>(), nullptr) << Op::family;
  AQUAVIS_OP_FAMILIES(AQV_EXPECT_MAKER)
#undef AQV_EXPECT_MAKER
}

TEST_P(OpFamilies, NullTensorPointersAreRejectedBeforeTheBackend) {
  AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  auto stream = device->create_stream();
  auto tensor = device->create_tensor({1, 2, 3, 4});
  EXPECT_THROW(device->upload_tensor(*stream, nullptr, *tensor), Error);
  EXPECT_THROW(device->download_tensor(*stream, *tensor, nullptr), Error);
  EXPECT_THROW(device->create_tensor({1, 0, 3, 4}), Error);
  EXPECT_THROW(device->create_image(ImageDesc{0, 4, 1, PixelFormat::u8}), Error);
  stream->finish();
}

INSTANTIATE_TEST_SUITE_P(AllDevices, OpFamilies, testing::ValuesIn(test::device_cases()), test::case_name);

// A device whose backend registered only what the test gives it; its resources are the CPU device's.
class TableDevice final : public Device {
 public:
  TableDevice(Device& inner, OpTable table) : inner_(inner), table_(std::move(table)) {}
  const DeviceInfo& info() const override { return inner_.info(); }
  std::unique_ptr<Stream> create_stream() override { return inner_.create_stream(); }
  const OpTable& op_table() const override { return table_; }

 protected:
  std::unique_ptr<DeviceImage> new_image(const ImageDesc& desc) override { return inner_.create_image(desc); }
  void record_upload(Stream& s, ConstImageView src, DeviceImage& dst) override { inner_.upload(s, src, dst); }
  void record_download(Stream& s, const DeviceImage& src, ImageView dst) override { inner_.download(s, src, dst); }
  std::unique_ptr<DeviceTensor> new_tensor(const reference::TensorShape& shape) override { return inner_.create_tensor(shape); }
  void record_upload_tensor(Stream& s, const float* src, DeviceTensor& dst) override { inner_.upload_tensor(s, src, dst); }
  void record_download_tensor(Stream& s, const DeviceTensor& src, float* dst) override { inner_.download_tensor(s, src, dst); }

 private:
  Device& inner_;
  OpTable table_;
};

int g_maker_calls = 0;
std::unique_ptr<Downscale> counting_maker(Device&, const Downscale::Spec&) {
  ++g_maker_calls;
  return nullptr;
}

TEST(OpTables, AFamilyTheBackendLacksIsBackendUnavailableNamingIt) {
  auto cpu = open_device(Backend::cpu, 0);
  TableDevice device(*cpu, OpTable{});
  try {
    make_downscale(device, ImageDesc{32, 16, 1, PixelFormat::u8}, 2);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::backend_unavailable);
    EXPECT_NE(std::string(e.what()).find("downscale"), std::string::npos) << e.what();
  }
}

TEST(OpTables, ASpecIsCheckedOnceBeforeAnyBackendSeesIt) {
  auto cpu = open_device(Backend::cpu, 0);
  OpTable table;
  table.add<Downscale>(&counting_maker);
  TableDevice device(*cpu, std::move(table));
  g_maker_calls = 0;
  EXPECT_THROW(make_downscale(device, ImageDesc{32, 16, 1, PixelFormat::u8}, 0), Error);  // factor 0
  EXPECT_THROW(make_downscale(device, ImageDesc{32, 16, 5, PixelFormat::u8}, 2), Error);  // 5 channels
  EXPECT_EQ(g_maker_calls, 0);
  EXPECT_EQ(make_downscale(device, ImageDesc{32, 16, 1, PixelFormat::u8}, 2), nullptr);
  EXPECT_EQ(g_maker_calls, 1);
}

TEST(OpTables, ACallIsCheckedOnceBeforeTheBackendRecordsIt) {
  auto cpu = open_device(Backend::cpu, 0);
  auto op = make_downscale(*cpu, ImageDesc{32, 16, 1, PixelFormat::u8}, 2);
  auto stream = cpu->create_stream();
  auto src = cpu->create_image(ImageDesc{32, 16, 1, PixelFormat::u8});
  auto wrong = cpu->create_image(ImageDesc{15, 8, 1, PixelFormat::u8});
  try {
    op->enqueue(*stream, *src, *wrong);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_NE(std::string(e.what()).find("16x8x1"), std::string::npos) << e.what();
  }
}

TEST(DeviceOptionsTest, TheCpuDeviceHasTheThreadsItWasOpenedWith) {
  DeviceOptions options;
  options.cpu_threads = 3;
  auto device = open_device(Backend::cpu, 0, options);
  EXPECT_NE(device->info().driver.find("3 threads"), std::string::npos) << device->info().driver;
  const auto listed = enumerate_devices(Backend::cpu, options);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_NE(listed[0].driver.find("3 threads"), std::string::npos) << listed[0].driver;
}

// Sets an environment variable for one scope and puts the old value back.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    had_ = std::getenv(name) != nullptr;
    if (value) ::setenv(name, value, 1);
    else ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (had_) ::setenv(name_, old_.c_str(), 1);
    else ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

TEST(DeviceOptionsTest, FromEnvironmentMapsTheDocumentedVariables) {
  ScopedEnv threads("OMP_NUM_THREADS", "4,2");
  ScopedEnv validation("AQUAVIS_VULKAN_VALIDATION", "1");
  ScopedEnv cache("AQUAVIS_CACHE_DIR", "/tmp/aquavis-cache-test");
  ScopedEnv tuning("AQUAVIS_OPENCL_TUNING", "vec=1");
  const DeviceOptions o = DeviceOptions::from_environment();
  EXPECT_EQ(o.cpu_threads, 4);
  EXPECT_TRUE(o.vulkan_validation);
  EXPECT_EQ(o.cache_dir, "/tmp/aquavis-cache-test");
  EXPECT_EQ(o.opencl_tuning, "vec=1");
  {
    ScopedEnv no_cache("AQUAVIS_CACHE_DIR", nullptr);
    ScopedEnv xdg("XDG_CACHE_HOME", "/tmp/xdg");
    EXPECT_EQ(DeviceOptions::from_environment().cache_dir, "/tmp/xdg/aquavis");
  }
  ScopedEnv no_threads("OMP_NUM_THREADS", "many");
  EXPECT_EQ(DeviceOptions::from_environment().cpu_threads, 0);  // not a count: one per CPU
  EXPECT_FALSE(DeviceOptions{}.vulkan_validation);
  EXPECT_TRUE(DeviceOptions{}.cache_dir.empty());
}

// Vulkan and OpenCL keep caches in DeviceOptions::cache_dir; one they cannot write is reported through
// the options' sink, never thrown.
class LogSinks : public testing::TestWithParam<test::DeviceCase> {};

TEST_P(LogSinks, ACacheFolderThatCannotBeWrittenIsReportedThroughTheSink) {
  const test::DeviceCase& c = GetParam();
  if (c.index < 0) {  // no device: a failure when the backend is required, else a visible skip
    AQV_OPEN_DEVICE_OR_SKIP(missing, c);
  }
  std::mutex mutex;
  std::vector<std::string> lines;
  DeviceOptions options = DeviceOptions::from_environment();
  options.cache_dir = "/proc/aquavis-no-such-folder";
  options.log = [&](LogLevel level, std::string_view message) {
    std::lock_guard lock(mutex);
    if (level == LogLevel::warning) lines.emplace_back(message);
  };
  {
    std::unique_ptr<Device> device;
    try {
      device = open_device(c.backend, c.index, options);
    } catch (const Error& e) {
      if (test::backend_required(c.backend)) FAIL() << e.what();
      GTEST_SKIP() << e.what();
    }
    auto op = make_downscale(*device, ImageDesc{32, 16, 1, PixelFormat::u8}, 2);  // builds a kernel
  }  // the Vulkan pipeline cache is saved when the device closes
  bool cache_line = false;
  for (const auto& l : lines) cache_line = cache_line || l.find("cache") != std::string::npos;
  EXPECT_TRUE(cache_line) << lines.size() << " warnings";
}

std::vector<test::DeviceCase> caching_device_cases() {  // the CPU backend keeps no cache
  std::vector<test::DeviceCase> cases;
  for (const auto& c : test::device_cases())
    if (c.backend != Backend::cpu) cases.push_back(c);
  return cases;
}
INSTANTIATE_TEST_SUITE_P(AllDevices, LogSinks, testing::ValuesIn(caching_device_cases()), test::case_name);

}  // namespace
