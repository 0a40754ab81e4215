#include "cl_common.hpp"


#include <algorithm>
#include <cstring>

namespace aquavis::opencl {

const char* cl_error_name(cl_int code) {
  switch (code) {
    case 0: return "CL_SUCCESS";
    case -1: return "CL_DEVICE_NOT_FOUND";
    case -2: return "CL_DEVICE_NOT_AVAILABLE";
    case -3: return "CL_COMPILER_NOT_AVAILABLE";
    case -4: return "CL_MEM_OBJECT_ALLOCATION_FAILURE";
    case -5: return "CL_OUT_OF_RESOURCES";
    case -6: return "CL_OUT_OF_HOST_MEMORY";
    case -7: return "CL_PROFILING_INFO_NOT_AVAILABLE";
    case -8: return "CL_MEM_COPY_OVERLAP";
    case -9: return "CL_IMAGE_FORMAT_MISMATCH";
    case -10: return "CL_IMAGE_FORMAT_NOT_SUPPORTED";
    case -11: return "CL_BUILD_PROGRAM_FAILURE";
    case -12: return "CL_MAP_FAILURE";
    case -13: return "CL_MISALIGNED_SUB_BUFFER_OFFSET";
    case -14: return "CL_EXEC_STATUS_ERROR_FOR_EVENTS_IN_WAIT_LIST";
    case -15: return "CL_COMPILE_PROGRAM_FAILURE";
    case -16: return "CL_LINKER_NOT_AVAILABLE";
    case -17: return "CL_LINK_PROGRAM_FAILURE";
    case -18: return "CL_DEVICE_PARTITION_FAILED";
    case -19: return "CL_KERNEL_ARG_INFO_NOT_AVAILABLE";
    case -30: return "CL_INVALID_VALUE";
    case -31: return "CL_INVALID_DEVICE_TYPE";
    case -32: return "CL_INVALID_PLATFORM";
    case -33: return "CL_INVALID_DEVICE";
    case -34: return "CL_INVALID_CONTEXT";
    case -35: return "CL_INVALID_QUEUE_PROPERTIES";
    case -36: return "CL_INVALID_COMMAND_QUEUE";
    case -37: return "CL_INVALID_HOST_PTR";
    case -38: return "CL_INVALID_MEM_OBJECT";
    case -39: return "CL_INVALID_IMAGE_FORMAT_DESCRIPTOR";
    case -40: return "CL_INVALID_IMAGE_SIZE";
    case -41: return "CL_INVALID_SAMPLER";
    case -42: return "CL_INVALID_BINARY";
    case -43: return "CL_INVALID_BUILD_OPTIONS";
    case -44: return "CL_INVALID_PROGRAM";
    case -45: return "CL_INVALID_PROGRAM_EXECUTABLE";
    case -46: return "CL_INVALID_KERNEL_NAME";
    case -47: return "CL_INVALID_KERNEL_DEFINITION";
    case -48: return "CL_INVALID_KERNEL";
    case -49: return "CL_INVALID_ARG_INDEX";
    case -50: return "CL_INVALID_ARG_VALUE";
    case -51: return "CL_INVALID_ARG_SIZE";
    case -52: return "CL_INVALID_KERNEL_ARGS";
    case -53: return "CL_INVALID_WORK_DIMENSION";
    case -54: return "CL_INVALID_WORK_GROUP_SIZE";
    case -55: return "CL_INVALID_WORK_ITEM_SIZE";
    case -56: return "CL_INVALID_GLOBAL_OFFSET";
    case -57: return "CL_INVALID_EVENT_WAIT_LIST";
    case -58: return "CL_INVALID_EVENT";
    case -59: return "CL_INVALID_OPERATION";
    case -60: return "CL_INVALID_GL_OBJECT";
    case -61: return "CL_INVALID_BUFFER_SIZE";
    case -62: return "CL_INVALID_MIP_LEVEL";
    case -63: return "CL_INVALID_GLOBAL_WORK_SIZE";
    case -64: return "CL_INVALID_PROPERTY";
    case -65: return "CL_INVALID_IMAGE_DESCRIPTOR";
    case -66: return "CL_INVALID_COMPILER_OPTIONS";
    case -67: return "CL_INVALID_LINKER_OPTIONS";
    case -68: return "CL_INVALID_DEVICE_PARTITION_COUNT";
    case -69: return "CL_INVALID_PIPE_SIZE";
    case -70: return "CL_INVALID_DEVICE_QUEUE";
    case -71: return "CL_INVALID_SPEC_ID";
    case -72: return "CL_MAX_SIZE_RESTRICTION_EXCEEDED";
    case -1001: return "CL_PLATFORM_NOT_FOUND_KHR";
    case -1121: return "CL_CONTEXT_TERMINATED_KHR";
    default: return "CL_UNKNOWN_ERROR";
  }
}

void throw_cl_error(const char* call, cl_int code, const char* file, int line, const std::string& detail) {
  const char* name = cl_error_name(code);
  const std::string unknown = std::string("CL_UNKNOWN_ERROR ") + std::to_string(code);
  std::string message = api_failure(call, std::strcmp(name, "CL_UNKNOWN_ERROR") == 0 ? unknown.c_str() : name, file, line);
  if (!detail.empty()) message += "\n" + detail;
  throw Error(ErrorKind::device, message);
}

namespace {
std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\0' || s.back() == ' ' || s.back() == '\n')) s.pop_back();
  const auto first = s.find_first_not_of(' ');
  return first == std::string::npos ? std::string() : s.substr(first);
}
}  // namespace

std::string device_string(cl_device_id device, cl_device_info what) {
  std::size_t size = 0;
  AQV_CL_CHECK(clGetDeviceInfo(device, what, 0, nullptr, &size));
  std::string s(size, '\0');
  if (size) AQV_CL_CHECK(clGetDeviceInfo(device, what, size, s.data(), nullptr));
  return trimmed(std::move(s));
}

std::string platform_string(cl_platform_id platform, cl_platform_info what) {
  std::size_t size = 0;
  AQV_CL_CHECK(clGetPlatformInfo(platform, what, 0, nullptr, &size));
  std::string s(size, '\0');
  if (size) AQV_CL_CHECK(clGetPlatformInfo(platform, what, size, s.data(), nullptr));
  return trimmed(std::move(s));
}

std::vector<ClDeviceEntry> list_devices() {
  constexpr cl_int platform_not_found_khr = -1001;
  cl_uint platform_count = 0;
  const cl_int rc = clGetPlatformIDs(0, nullptr, &platform_count);
  if (rc == platform_not_found_khr || (rc == CL_SUCCESS && platform_count == 0)) return {};
  try {
    if (rc != CL_SUCCESS) throw_cl_error("clGetPlatformIDs(0, nullptr, &platform_count)", rc, __FILE__, __LINE__);
    std::vector<cl_platform_id> platforms(platform_count);
    AQV_CL_CHECK(clGetPlatformIDs(platform_count, platforms.data(), nullptr));
    std::vector<ClDeviceEntry> list;
    for (cl_platform_id platform : platforms) {
      cl_uint device_count = 0;
      const cl_int drc = clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, 0, nullptr, &device_count);
      if (drc == CL_DEVICE_NOT_FOUND || device_count == 0) continue;
      if (drc != CL_SUCCESS) {
        // Listing has no options, so no sink of its own: the default one.
        log_to_spdlog(LogLevel::warning, std::string("OpenCL: skipping a platform whose devices cannot be listed: clGetDeviceIDs failed: ") +
                                             cl_error_name(drc) + " (" + std::to_string(drc) + ")");
        continue;
      }
      std::vector<cl_device_id> devices(device_count);
      AQV_CL_CHECK(clGetDeviceIDs(platform, CL_DEVICE_TYPE_ALL, device_count, devices.data(), nullptr));
      const std::string platform_name = platform_string(platform, CL_PLATFORM_NAME);
      for (cl_device_id device : devices) {
        ClDeviceEntry e;
        e.platform = platform;
        e.device = device;
        DeviceInfo& d = e.info;
        d.backend = Backend::opencl;
        d.index = int(list.size());
        d.name = device_string(device, CL_DEVICE_NAME);
        d.vendor = device_string(device, CL_DEVICE_VENDOR);
        d.driver = device_string(device, CL_DRIVER_VERSION) + " (" + platform_name + ")";
        d.api_version = device_string(device, CL_DEVICE_VERSION);
        const auto type = device_value<cl_device_type>(device, CL_DEVICE_TYPE);
        d.software = (type & CL_DEVICE_TYPE_CPU) != 0;
        d.gpu = (type & CL_DEVICE_TYPE_GPU) != 0;
        d.memory_bytes = device_value<cl_ulong>(device, CL_DEVICE_GLOBAL_MEM_SIZE);
        d.max_allocation_bytes = device_value<cl_ulong>(device, CL_DEVICE_MAX_MEM_ALLOC_SIZE);
        d.max_workgroup_size = std::uint32_t(
            std::min<std::size_t>(device_value<std::size_t>(device, CL_DEVICE_MAX_WORK_GROUP_SIZE), 0xffffffffu));
        d.compute_units = device_value<cl_uint>(device, CL_DEVICE_MAX_COMPUTE_UNITS);
        d.subgroup_size = 0;  // OpenCL 1.2 has no portable query; kernels never assume one
        list.push_back(std::move(e));
      }
    }
    return list;
  } catch (const Error& e) {
    if (e.kind() == ErrorKind::backend_unavailable) throw;
    throw Error(ErrorKind::backend_unavailable, std::string("OpenCL is unusable: ") + e.what());
  }
}

}  // namespace aquavis::opencl
