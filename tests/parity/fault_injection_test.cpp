// The device fault-injection seam (host/src/core/fault_injection.hpp) on every device: each of its four
// points (allocation, submit, wait, program build), armed, ends the pipeline's work with the Error a real
// failure gives -- ErrorKind::device naming the API call, or ErrorKind::timeout for a wait that times
// out -- and a device opened afresh after a transient fault works again. The CPU backend has no program
// build: its build point is never reached (checked, not skipped).
#include <gtest/gtest.h>

#include <string>

#include "../../host/src/core/fault_injection.hpp"
#include "aquavis/error.hpp"
#include "aquavis/pipeline.hpp"
#include "aquavis/synthetic_scene.hpp"
#include "support/backends.hpp"

using namespace aquavis;
namespace fi = aquavis::fault_injection;

namespace {

// The API call a failure at each point must name, per backend ("" where the backend has no such call).
std::string call_named(Backend backend, fi::Point point) {
  switch (backend) {
    case Backend::cpu:
      switch (point) {
        case fi::Point::alloc: return "std::bad_alloc";
        case fi::Point::submit: return "CPU stream submit";
        case fi::Point::wait: return "Stream::wait";
        case fi::Point::build: return "";
      }
      break;
    case Backend::vulkan:
      switch (point) {
        case fi::Point::alloc: return "vkAllocateMemory";
        case fi::Point::submit: return "vkQueueSubmit";
        case fi::Point::wait: return "vkWaitForFences";
        case fi::Point::build: return "vkCreateComputePipelines";
      }
      break;
    case Backend::opencl:
      switch (point) {
        case fi::Point::alloc: return "clCreateBuffer";
        case fi::Point::submit: return "clEnqueueNDRangeKernel";
        case fi::Point::wait: return "clGetEventInfo";
        case fi::Point::build: return "clBuildProgram";
      }
      break;
  }
  return "";
}

PipelineParams small_pipeline() {
  PipelineParams p;
  p.tracker = TrackerKind::fct;  // no model files; every stage on the device
  return p;
}

// Opens the case's device and runs the pipeline over `frames` frames of the synthetic scene.
void run_pipeline(const test::DeviceCase& c, int frames) {
  auto device = open_device(c.backend, c.index, DeviceOptions::from_environment());
  Pipeline pipeline(*device, small_pipeline());
  const SyntheticScene scene;
  for (int i = 0; i < frames; ++i) pipeline.process(scene.frame(i).view(), i / 15.0);
}

struct Outcome {
  bool threw = false;
  ErrorKind kind = ErrorKind::invalid_argument;
  std::string message;
};

Outcome run_armed(const test::DeviceCase& c, const std::string& spec, int frames = 12) {
  fi::arm(spec);
  Outcome o;
  try {
    run_pipeline(c, frames);
  } catch (const Error& e) {
    o = {true, e.kind(), e.what()};
  }
  fi::disarm();
  return o;
}

class FaultInjection : public testing::TestWithParam<test::DeviceCase> {
 protected:
  void SetUp() override {
    // The device must exist (or the case is a visible skip / a required-backend failure).
    AQV_OPEN_DEVICE_OR_SKIP(device, GetParam());
  }
  void TearDown() override {
    fi::disarm();
    test::expect_no_validation_messages();
  }
};

TEST_P(FaultInjection, EachPointFailsWithTheDeviceErrorNamingTheCall) {
  const Backend backend = GetParam().backend;
  for (fi::Point point : {fi::Point::alloc, fi::Point::submit, fi::Point::wait, fi::Point::build}) {
    SCOPED_TRACE(fi::to_string(point));
    // The third call at the point, so that the failure comes after work that succeeded.
    const std::string spec = std::string(fi::to_string(point)) + ":fail@3";
    const Outcome o = run_armed(GetParam(), spec);
    const std::string call = call_named(backend, point);
    if (call.empty()) {  // the CPU backend's kernels are compiled in: no build to fail
      EXPECT_FALSE(o.threw) << o.message;
      continue;
    }
    ASSERT_TRUE(o.threw) << spec << " was never reached";
    EXPECT_EQ(o.kind, ErrorKind::device) << o.message;
    EXPECT_NE(o.message.find(call), std::string::npos) << "the message names " << call << ": " << o.message;
  }
}

TEST_P(FaultInjection, AWaitThatTimesOutIsATimeoutError) {
  const Outcome o = run_armed(GetParam(), "wait:timeout@2");
  ASSERT_TRUE(o.threw);
  EXPECT_EQ(o.kind, ErrorKind::timeout) << o.message;
  EXPECT_NE(o.message.find(call_named(GetParam().backend, fi::Point::wait)), std::string::npos) << o.message;
  const bool says_so = o.message.find("timed out") != std::string::npos || o.message.find("VK_TIMEOUT") != std::string::npos;
  EXPECT_TRUE(says_so) << o.message;
}

TEST_P(FaultInjection, TheCpuBackendNeverBuilds) {
  if (GetParam().backend != Backend::cpu) {
    // Vulkan and OpenCL build their pipelines/programs: a build is counted.
    fi::arm("build:fail@1000000000");
    run_pipeline(GetParam(), 2);
    EXPECT_GT(fi::calls(fi::Point::build), 0);
    return;
  }
  fi::arm("build:fail@1");
  run_pipeline(GetParam(), 2);
  EXPECT_EQ(fi::calls(fi::Point::build), 0);
  EXPECT_EQ(fi::injected(), 0);
}

TEST_P(FaultInjection, ATransientFaultFailsOnceAndAFreshDeviceWorksAgain) {
  for (const char* spec : {"submit:fail-once@2", "wait:timeout-once@2", "alloc:fail-once@2"}) {
    SCOPED_TRACE(spec);
    fi::arm(spec);
    EXPECT_THROW(run_pipeline(GetParam(), 12), Error);
    EXPECT_EQ(fi::injected(), 1);
    // Still armed: the count is past the one faulty call, so the device, opened again, just works.
    EXPECT_NO_THROW(run_pipeline(GetParam(), 12));
    EXPECT_EQ(fi::injected(), 1);
    fi::disarm();
  }
}

INSTANTIATE_TEST_SUITE_P(AllDevices, FaultInjection, testing::ValuesIn(test::device_cases()), test::case_name);

TEST(FaultInjectionSpec, UnarmedItCountsNothing) {
  fi::disarm();
  EXPECT_EQ(fi::check(fi::Point::alloc), fi::Effect::none);
  auto cpu = open_device(Backend::cpu, 0);
  Pipeline pipeline(*cpu, small_pipeline());
  const SyntheticScene scene;
  pipeline.process(scene.frame(0).view(), 0);
  EXPECT_EQ(fi::calls(fi::Point::alloc), 0);
  EXPECT_EQ(fi::calls(fi::Point::wait), 0);
}

TEST(FaultInjectionSpec, CountsFromOneAndKeepsFailingUnlessOnce) {
  fi::arm("alloc:fail@2,wait:timeout-once@1");
  EXPECT_EQ(fi::check(fi::Point::alloc), fi::Effect::none);
  EXPECT_EQ(fi::check(fi::Point::alloc), fi::Effect::fail);
  EXPECT_EQ(fi::check(fi::Point::alloc), fi::Effect::fail);
  EXPECT_EQ(fi::check(fi::Point::wait), fi::Effect::timeout);
  EXPECT_EQ(fi::check(fi::Point::wait), fi::Effect::none);
  EXPECT_EQ(fi::check(fi::Point::submit), fi::Effect::none);
  EXPECT_EQ(fi::calls(fi::Point::alloc), 3);
  EXPECT_EQ(fi::injected(), 3);
  fi::disarm();
}

TEST(FaultInjectionSpec, AMalformedSpecIsAnInvalidArgumentNamingIt) {
  for (const char* spec : {"alloc", "alloc:fail", "alloc:fail@0", "alloc:fail@x", "disk:fail@1", "alloc:explode@1", "submit:timeout@1"}) {
    try {
      fi::arm(spec);
      ADD_FAILURE() << spec << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::invalid_argument) << spec;
      EXPECT_NE(std::string(e.what()).find(spec), std::string::npos) << e.what();
    }
  }
  fi::disarm();
}

}  // namespace
