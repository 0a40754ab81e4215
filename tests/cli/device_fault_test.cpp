// `aquavis run` when its device fails (issue 18, "Device faults"), on every device: each fault point of
// the injection seam (AQUAVIS_INJECT_FAULT, host/src/core/fault_injection.hpp), armed mid-run, ends the
// run with the documented exit code (1 for a failed call, 5 for a wait that timed out) and a message
// naming the API call, after the summary, with every JSON line written before the fault whole and in
// order; a transient fault with --reconnect reopens the device and the run completes.
//
// Where mid-run is: this test counts each point's calls in-process over the same pipeline on the same
// device (the CLI's calls are the same calls), and arms the first call after frame 5.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../../host/src/core/fault_injection.hpp"
#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "command.hpp"
#include "support/backends.hpp"

namespace fs = std::filesystem;
namespace fi = aquavis::fault_injection;
using namespace aquavis;

namespace {

constexpr int kFrames = 30;      // the run's length
constexpr int kCleanFrames = 5;  // frames before the fault

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string call_named(Backend backend, fi::Point point) {
  switch (point) {
    case fi::Point::alloc: return backend == Backend::cpu ? "std::bad_alloc" : backend == Backend::vulkan ? "vkAllocateMemory" : "clCreateBuffer";
    case fi::Point::submit: return backend == Backend::cpu ? "CPU stream submit" : backend == Backend::vulkan ? "vkQueueSubmit" : "clEnqueueNDRangeKernel";
    case fi::Point::wait: return backend == Backend::cpu ? "Stream::wait" : backend == Backend::vulkan ? "vkWaitForFences" : "clGetEventInfo";
    case fi::Point::build: return backend == Backend::cpu ? "" : backend == Backend::vulkan ? "vkCreateComputePipelines" : "clBuildProgram";
  }
  return "";
}

// The calls at `point` after the device is opened and `frames` frames are processed, as `aquavis run
// --tracker fct` on the synthetic scene makes them.
long calls_after(const test::DeviceCase& c, fi::Point point, int frames) {
  fi::arm(std::string(fi::to_string(point)) + ":fail@1000000000");  // armed to count, never reached
  {
    auto device = open_device(c.backend, c.index, DeviceOptions::from_environment());
    PipelineParams p;
    p.tracker = TrackerKind::fct;
    p.detect.download_mask = false;  // as run without --masks
    Pipeline pipeline(*device, p);
    const SyntheticScene scene;
    for (int i = 0; i < frames; ++i) pipeline.process(scene.frame(i).view(), i / 15.0);
  }
  const long n = fi::calls(point);
  fi::disarm();
  return n;
}

struct JsonLines {
  std::vector<nlohmann::json> lines;
  bool ends_with_newline = true;
};

JsonLines read_json_lines(const fs::path& p) {
  JsonLines out;
  std::ifstream in(p, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  out.ends_with_newline = text.empty() || text.back() == '\n';
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    EXPECT_NO_THROW(out.lines.push_back(nlohmann::json::parse(line))) << "line " << out.lines.size() + 1 << ": " << line;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

class DeviceFault : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void SetUp() override {
    AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
    dir = fs::temp_directory_path() / ("aquavis_fault_" + std::to_string(::getpid()) + "_" + GetParam().label);
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    fi::disarm();
    fs::remove_all(dir);
  }
  test::CommandResult run_env(const std::string& spec, const std::string& extra) const {
    const auto& c = GetParam();
    const std::string args = "run --frames " + std::to_string(kFrames) + " --tracker fct -q --backend " + std::string(to_string(c.backend)) +
                             " --device " + std::to_string(c.index) + " --json " + (dir / "run.jsonl").string() + " " + extra;
    ::setenv("AQUAVIS_INJECT_FAULT", spec.c_str(), 1);
    auto r = test::run_aquavis(args);
    ::unsetenv("AQUAVIS_INJECT_FAULT");
    return r;
  }
  fs::path dir;
};

TEST_P(DeviceFault, EachPointEndsTheRunWithItsExitCodeAfterTheOutputsSoFar) {
  const Backend backend = GetParam().backend;
  struct Row {
    fi::Point point;
    const char* effect;
    int exit_code;
  };
  for (const Row& row : {Row{fi::Point::alloc, "fail", 1}, Row{fi::Point::submit, "fail", 1}, Row{fi::Point::wait, "fail", 1},
                         Row{fi::Point::wait, "timeout", 5}, Row{fi::Point::build, "fail", 1}}) {
    const std::string call = call_named(backend, row.point);
    const long before = calls_after(GetParam(), row.point, kCleanFrames), total = calls_after(GetParam(), row.point, kFrames);
    SCOPED_TRACE(std::string(fi::to_string(row.point)) + ":" + row.effect + ", " + std::to_string(before) + " calls in " +
                 std::to_string(kCleanFrames) + " frames, " + std::to_string(total) + " in " + std::to_string(kFrames));
    if (call.empty()) {  // the CPU backend has no program build: the point is never reached
      EXPECT_EQ(total, 0);
      const auto r = run_env("build:fail@1", "");
      EXPECT_EQ(r.code, 0) << r.output;
      continue;
    }
    ASSERT_GT(total, 0) << "the point is never reached";
    // Mid-run where the point has calls after frame 5 (allocations and builds may all come earlier:
    // then the first call, before any frame).
    const bool mid_run = total > before;
    const long at = mid_run ? before + 1 : 1;
    const auto r = run_env(std::string(fi::to_string(row.point)) + ":" + row.effect + "@" + std::to_string(at), "");
    EXPECT_EQ(r.code, row.exit_code) << r.output;
    EXPECT_TRUE(contains(r.output, call)) << "names " << call << ": " << r.output;
    const JsonLines json = read_json_lines(dir / "run.jsonl");
    EXPECT_TRUE(json.ends_with_newline) << "a half-written last line";
    for (std::size_t i = 0; i < json.lines.size(); ++i) EXPECT_EQ(json.lines[i]["frame"], int(i + 1));
    if (mid_run) {
      EXPECT_GE(json.lines.size(), std::size_t(kCleanFrames)) << r.output;
      EXPECT_LT(json.lines.size(), std::size_t(kFrames)) << r.output;
      EXPECT_TRUE(contains(r.output, "run: " + std::to_string(json.lines.size()) + " frames on")) << "the summary, then the error: " << r.output;
    }
  }
}

TEST_P(DeviceFault, ATransientFaultWithReconnectReopensTheDeviceAndTheRunCompletes) {
  const Backend backend = GetParam().backend;
  for (const char* effect : {"submit:fail-once", "wait:timeout-once", "wait:fail-once"}) {
    SCOPED_TRACE(effect);
    const fi::Point point = contains(effect, "submit") ? fi::Point::submit : fi::Point::wait;
    const long at = calls_after(GetParam(), point, kCleanFrames) + 1;
    const std::string spec = std::string(effect) + "@" + std::to_string(at);
    // Without --reconnect the transient fault still ends the run.
    auto r = run_env(spec, "");
    EXPECT_NE(r.code, 0) << r.output;
    r = run_env(spec, "--reconnect 2 --reconnect-delay 0");
    ASSERT_EQ(r.code, 0) << r.output;
    EXPECT_TRUE(contains(r.output, "device fault")) << r.output;
    EXPECT_TRUE(contains(r.output, call_named(backend, point))) << r.output;
    EXPECT_TRUE(contains(r.output, "reopening the device")) << r.output;
    EXPECT_TRUE(contains(r.output, "device reopened 1 times")) << r.output;
    const JsonLines json = read_json_lines(dir / "run.jsonl");
    ASSERT_EQ(json.lines.size(), std::size_t(kFrames)) << "one line per frame, the faulty one processed again";
    for (std::size_t i = 0; i < json.lines.size(); ++i) EXPECT_EQ(json.lines[i]["frame"], int(i + 1));
  }
}

TEST_P(DeviceFault, APersistentFaultWithReconnectStopsAfterItsAttempts) {
  const long at = calls_after(GetParam(), fi::Point::submit, kCleanFrames) + 1;
  const auto r = run_env("submit:fail@" + std::to_string(at), "--reconnect 2 --reconnect-delay 0");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "attempt 2 of 2")) << r.output;
  EXPECT_TRUE(contains(r.output, call_named(GetParam().backend, fi::Point::submit))) << r.output;
  const JsonLines json = read_json_lines(dir / "run.jsonl");
  EXPECT_GE(json.lines.size(), std::size_t(kCleanFrames));
}

INSTANTIATE_TEST_SUITE_P(AllDevices, DeviceFault, testing::ValuesIn(test::device_cases()), test::case_name);

}  // namespace
