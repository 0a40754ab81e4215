// The CPU backend's memory guard (host/src/cpu/cpu_memory.hpp, issue 18): images, tensors and MSRCR's
// scratch are reserved against one limit before they are allocated, so an input too large for the
// machine is a clear Error(invalid_argument) naming the size and the limit -- in-process with a small
// limit, and through `aquavis enhance` of a 20000x20000 PNG under an address-space limit, where without
// the guard the process grew to 18 GB or died of std::bad_alloc.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "aquavis/device.hpp"
#include "aquavis/enhancer.hpp"
#include "aquavis/error.hpp"
#include "aquavis/ops/background_model.hpp"
#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"

using namespace aquavis;
namespace fs = std::filesystem;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::unique_ptr<Device> cpu_with_limit(std::uint64_t bytes) {
  DeviceOptions o;
  o.cpu_memory_limit = bytes;
  return open_device(Backend::cpu, 0, o);
}

TEST(CpuMemoryGuard, TheDeviceReportsItsLimit) {
  auto device = cpu_with_limit(3u << 20);
  EXPECT_EQ(device->info().memory_bytes, 3u << 20);
  EXPECT_EQ(device->info().max_allocation_bytes, 3u << 20);
  auto by_default = open_device(Backend::cpu, 0);
  EXPECT_GT(by_default->info().memory_bytes, 0u) << "half the physical memory";
}

TEST(CpuMemoryGuard, AnImagePastTheLimitIsAnErrorNamingItsSizeAndTheLimit) {
  auto device = cpu_with_limit(1u << 20);  // 1 MiB
  const ImageDesc vga{640, 480, 3};         // 921600 bytes
  auto first = device->create_image(vga);
  try {
    auto second = device->create_image(vga);
    FAIL() << "two 900 KB images fit a 1 MiB limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_TRUE(contains(e.what(), "921600 bytes")) << e.what();
    EXPECT_TRUE(contains(e.what(), "1048576 bytes")) << e.what();
    EXPECT_TRUE(contains(e.what(), "memory limit")) << e.what();
  }
  first.reset();  // its reservation goes with it
  EXPECT_NO_THROW(device->create_image(vga));
}

TEST(CpuMemoryGuard, ATensorCountsToo) {
  auto device = cpu_with_limit(1u << 20);
  EXPECT_NO_THROW(device->create_tensor({1, 16, 64, 64}));          // 256 KiB
  EXPECT_THROW(device->create_tensor({1, 64, 64, 128}), Error);     // 2 MiB
}

TEST(CpuMemoryGuard, MsrcrsPlanesAreReservedUpFront) {
  // 320x240 colour: the frame and its output (450 KB) fit 4 MiB; MSRCR's nine blurred planes and its
  // levels, retinex and bins (~5.8 MB) do not.
  auto device = cpu_with_limit(4u << 20);
  const SyntheticScene scene;
  FrameEnhancer enhancer(*device, MsrcrParams{});
  try {
    enhancer.enhance(scene.frame(0).view());
    FAIL() << "MSRCR at 320x240 fits 4 MiB";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_TRUE(contains(e.what(), "MSRCR of a 320x240 image")) << e.what();
    EXPECT_TRUE(contains(e.what(), "memory limit")) << e.what();
  }
  EXPECT_EQ(device->info().memory_bytes, 4u << 20);
  auto roomy = cpu_with_limit(64u << 20);
  FrameEnhancer fits(*roomy, MsrcrParams{});
  EXPECT_NO_THROW(fits.enhance(scene.frame(0).view()));
}

TEST(CpuMemoryGuard, TheBackgroundModelIsReservedUpFront) {
  // GMM, 3 components: 15 floats a pixel, 4.6 MB at 320x240.
  auto device = cpu_with_limit(4u << 20);
  try {
    make_background_model(*device, BackgroundParams{}, ImageDesc{320, 240, 3});
    FAIL() << "a 320x240 GMM fits 4 MiB";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_TRUE(contains(e.what(), "background model of a 320x240 frame")) << e.what();
  }
  EXPECT_NO_THROW(make_background_model(*device, BackgroundParams{}, ImageDesc{80, 60, 3}));
}

TEST(CpuMemoryGuard, ThePipelineUnderASmallLimitIsRefusedUpFront) {
  auto device = cpu_with_limit(4u << 20);
  const SyntheticScene scene;
  try {
    Pipeline pipeline(*device, PipelineParams{});
    pipeline.process(scene.frame(0).view(), 0);
    FAIL() << "the pipeline at 320x240 fits 4 MiB";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::invalid_argument);
    EXPECT_TRUE(contains(e.what(), "memory limit")) << e.what();
  }
  auto roomy = cpu_with_limit(256u << 20);
  Pipeline pipeline(*roomy, PipelineParams{});
  EXPECT_NO_THROW(pipeline.process(scene.frame(0).view(), 0));
}

TEST(CpuMemoryGuard, TheEnvironmentSetsTheLimit) {
  ::setenv("AQUAVIS_CPU_MEMORY_LIMIT", "64M", 1);
  EXPECT_EQ(DeviceOptions::from_environment().cpu_memory_limit, 64u << 20);
  ::setenv("AQUAVIS_CPU_MEMORY_LIMIT", "2G", 1);
  EXPECT_EQ(DeviceOptions::from_environment().cpu_memory_limit, 2ull << 30);
  ::setenv("AQUAVIS_CPU_MEMORY_LIMIT", "12345", 1);
  EXPECT_EQ(DeviceOptions::from_environment().cpu_memory_limit, 12345u);
  for (const char* bad : {"lots", "-5", "0", "5X", "64 M"}) {
    ::setenv("AQUAVIS_CPU_MEMORY_LIMIT", bad, 1);
    EXPECT_THROW(DeviceOptions::from_environment(), Error) << bad;
  }
  ::unsetenv("AQUAVIS_CPU_MEMORY_LIMIT");
  EXPECT_EQ(DeviceOptions::from_environment().cpu_memory_limit, 0u);
}

// `aquavis ARGS` in a child under an address-space limit (0: none) and an environment variable;
// returns the exit code (128 + signal) and its output.
std::pair<int, std::string> run_limited(const std::string& args, rlim_t address_space, const std::string& env, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (address_space) {
      const rlimit r{address_space, address_space};
      ::setrlimit(RLIMIT_AS, &r);
    }
    if (!env.empty()) ::putenv(const_cast<char*>(env.c_str()));
    const std::string cmd = std::string("exec ") + AQUAVIS_EXE + " " + args + " > " + log.string() + " 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::ifstream in(log);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), std::string((std::istreambuf_iterator<char>(in)), {})};
}

class CpuMemoryGuardCli : public testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("aquavis_memguard_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

TEST_F(CpuMemoryGuardCli, EnhanceOfAnImagePastTheLimitIsExit2NamingTheLimit) {
  cv::Mat image(1000, 1000, CV_8UC3, cv::Scalar(40, 90, 120));
  ASSERT_TRUE(cv::imwrite((dir / "big.png").string(), image));
  const auto [code, output] = run_limited("enhance " + (dir / "big.png").string() + " -o " + (dir / "out.png").string() + " --backend cpu",
                                          0, "AQUAVIS_CPU_MEMORY_LIMIT=16M", dir / "log.txt");
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "memory limit")) << output;
  EXPECT_TRUE(contains(output, "16777216 bytes")) << output;
  EXPECT_FALSE(fs::exists(dir / "out.png")) << "no partial output";
}

TEST_F(CpuMemoryGuardCli, A20000x20000PngUnderAnAddressSpaceLimitIsAClearErrorNotAnOutOfMemoryDeath) {
#ifdef __SANITIZE_ADDRESS__
  // ASan reserves terabytes of shadow address space at start, so no RLIMIT_AS can apply to its binaries.
  GTEST_SKIP() << "an address-space limit under AddressSanitizer (the plain build runs this test)";
#endif
  {
    const cv::Mat huge(20000, 20000, CV_8UC1, cv::Scalar(100));  // 400 MB here, a few hundred KB as PNG
    ASSERT_TRUE(cv::imwrite((dir / "huge.png").string(), huge, {cv::IMWRITE_PNG_COMPRESSION, 1}));
  }
  // 8 GiB of address space: the decoded frame and its device images fit (the default limit is half of
  // it), MSRCR's planes (~9 GB) do not.
  const auto [code, output] = run_limited("enhance " + (dir / "huge.png").string() + " -o " + (dir / "out.png").string() + " --backend cpu",
                                          rlim_t(8) << 30, "", dir / "log.txt");
  EXPECT_LT(code, 128) << "killed by a signal: " << output;
  EXPECT_FALSE(contains(output, "unexpected failure")) << output;
  EXPECT_EQ(code, 2) << output;
  EXPECT_TRUE(contains(output, "memory limit")) << output;
  EXPECT_TRUE(contains(output, "20000x20000")) << "names the size: " << output;
  EXPECT_TRUE(contains(output, "MSRCR")) << "names what needs it: " << output;
}

}  // namespace
