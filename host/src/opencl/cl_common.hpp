// Shared helpers of the OpenCL backend: error checking, owning handles, device queries.
#pragma once
#include <CL/cl.h>

#include <string>
#include <utility>
#include <vector>

#include "../core/fault_injection.hpp"
#include "aquavis/device.hpp"
#include "aquavis/error.hpp"

namespace aquavis::opencl {

// The name of a cl_int result code ("CL_OUT_OF_RESOURCES"); "CL_UNKNOWN_ERROR" for codes it does not know.
const char* cl_error_name(cl_int code);
// Throws Error(ErrorKind::device, api_failure(call, cl_error_name(code), file, line) + detail).
[[noreturn]] void throw_cl_error(const char* call, cl_int code, const char* file, int line,
                                 const std::string& detail = {});

// Sets a kernel's arguments in order; a failure names the kernel and the argument index.
template <typename... Args>
void set_args(cl_kernel kernel, const char* name, const Args&... args) {
  cl_uint index = 0;
  auto one = [&](const auto& value) {
    const cl_int rc = clSetKernelArg(kernel, index, sizeof(value), &value);
    if (rc != CL_SUCCESS)
      throw_cl_error(("clSetKernelArg(" + std::string(name) + ", " + std::to_string(index) + ")").c_str(), rc, __FILE__,
                     __LINE__);
    ++index;
  };
  (one(args), ...);
}

inline std::size_t round_up(std::size_t v, std::size_t m) { return (v + m - 1) / m * m; }
inline std::size_t floor_pow2(std::size_t v) {
  std::size_t p = 1;
  while (p * 2 <= v) p *= 2;
  return p;
}

}  // namespace aquavis::opencl

namespace aquavis::opencl {
// clCreateBuffer at the allocation fault-injection point (core/fault_injection.hpp): when a test arms
// it, no buffer is made and *err is CL_MEM_OBJECT_ALLOCATION_FAILURE, as from a driver out of memory.
inline cl_mem create_buffer(cl_context context, cl_mem_flags flags, std::size_t size, void* host, cl_int* err) {
  if (fault_injection::fails(fault_injection::Point::alloc)) {
    *err = CL_MEM_OBJECT_ALLOCATION_FAILURE;
    return nullptr;
  }
  return clCreateBuffer(context, flags, size, host, err);
}
}  // namespace aquavis::opencl

// Checks a call that returns a cl_int.
#define AQV_CL_CHECK(call)                                                                 \
  do {                                                                                     \
    const cl_int aqv_cl_code_ = (call);                                                    \
    if (aqv_cl_code_ != CL_SUCCESS)                                                        \
      ::aquavis::opencl::throw_cl_error(#call, aqv_cl_code_, __FILE__, __LINE__);          \
  } while (0)
// Checks the errcode_ret of a call that returns an object: AQV_CL_CHECK_CODE("clCreateBuffer", err).
#define AQV_CL_CHECK_CODE(name, code)                                                      \
  do {                                                                                     \
    const cl_int aqv_cl_code_ = (code);                                                    \
    if (aqv_cl_code_ != CL_SUCCESS)                                                        \
      ::aquavis::opencl::throw_cl_error(name, aqv_cl_code_, __FILE__, __LINE__);           \
  } while (0)

namespace aquavis::opencl {

// Owning handles; release in the destructor never throws.
template <typename T, cl_int (*Release)(T), cl_int (*Retain)(T)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(T h) : h_(h) {}  // adopts a reference
  Handle(const Handle& o) : h_(o.h_) { if (h_) Retain(h_); }
  Handle(Handle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  Handle& operator=(Handle o) noexcept { std::swap(h_, o.h_); return *this; }
  ~Handle() { if (h_) Release(h_); }
  T get() const { return h_; }
  explicit operator bool() const { return h_ != nullptr; }
  T release() { return std::exchange(h_, nullptr); }

 private:
  T h_ = nullptr;
};

using ContextHandle = Handle<cl_context, clReleaseContext, clRetainContext>;
using QueueHandle = Handle<cl_command_queue, clReleaseCommandQueue, clRetainCommandQueue>;
using MemHandle = Handle<cl_mem, clReleaseMemObject, clRetainMemObject>;
using ProgramHandle = Handle<cl_program, clReleaseProgram, clRetainProgram>;
using KernelHandle = Handle<cl_kernel, clReleaseKernel, clRetainKernel>;
using EventHandle = Handle<cl_event, clReleaseEvent, clRetainEvent>;

std::string device_string(cl_device_id device, cl_device_info what);
std::string platform_string(cl_platform_id platform, cl_platform_info what);
template <typename T>
T device_value(cl_device_id device, cl_device_info what) {
  T value{};
  AQV_CL_CHECK(clGetDeviceInfo(device, what, sizeof(T), &value, nullptr));
  return value;
}

struct ClDeviceEntry {
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
  DeviceInfo info;
};
// Every device of every platform, flattened in platform order; index = position in this list.
// Empty when there is no OpenCL platform; throws Error(backend_unavailable) when the API fails.
std::vector<ClDeviceEntry> list_devices();

}  // namespace aquavis::opencl
