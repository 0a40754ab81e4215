// The Vulkan instance, the validation messenger and the description of physical devices.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string_view>

#include "aquavis/vulkan.hpp"
#include "vk_common.hpp"

namespace aquavis {
namespace {
std::atomic<std::uint64_t> g_validation_messages{0};
}  // namespace

std::uint64_t vulkan_validation_message_count() { return g_validation_messages.load(); }

namespace vk {

const char* result_name(VkResult result) {
  switch (result) {
#define AQV_VK_CASE(x) \
  case x: return #x;
    AQV_VK_CASE(VK_SUCCESS)
    AQV_VK_CASE(VK_NOT_READY)
    AQV_VK_CASE(VK_TIMEOUT)
    AQV_VK_CASE(VK_EVENT_SET)
    AQV_VK_CASE(VK_EVENT_RESET)
    AQV_VK_CASE(VK_INCOMPLETE)
    AQV_VK_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    AQV_VK_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    AQV_VK_CASE(VK_ERROR_INITIALIZATION_FAILED)
    AQV_VK_CASE(VK_ERROR_DEVICE_LOST)
    AQV_VK_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    AQV_VK_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    AQV_VK_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    AQV_VK_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    AQV_VK_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    AQV_VK_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    AQV_VK_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    AQV_VK_CASE(VK_ERROR_FRAGMENTED_POOL)
    AQV_VK_CASE(VK_ERROR_UNKNOWN)
    AQV_VK_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    AQV_VK_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    AQV_VK_CASE(VK_ERROR_FRAGMENTATION)
    AQV_VK_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    AQV_VK_CASE(VK_PIPELINE_COMPILE_REQUIRED)
    AQV_VK_CASE(VK_ERROR_SURFACE_LOST_KHR)
    AQV_VK_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    AQV_VK_CASE(VK_SUBOPTIMAL_KHR)
    AQV_VK_CASE(VK_ERROR_OUT_OF_DATE_KHR)
    AQV_VK_CASE(VK_ERROR_INCOMPATIBLE_DISPLAY_KHR)
    AQV_VK_CASE(VK_ERROR_VALIDATION_FAILED_EXT)
    AQV_VK_CASE(VK_ERROR_INVALID_SHADER_NV)
    AQV_VK_CASE(VK_ERROR_NOT_PERMITTED_KHR)
#undef AQV_VK_CASE
    default: break;
  }
  return "VK_RESULT(unknown)";
}

void throw_failure(VkResult result, const char* call, const char* file, int line) {
  std::string code = result_name(result);
  if (code == "VK_RESULT(unknown)") code = "VK_RESULT(" + std::to_string(int(result)) + ")";
  // Name only the source file, not the build machine's path.
  const char* base = std::strrchr(file, '/');
  throw Error(result == VK_TIMEOUT ? ErrorKind::timeout : ErrorKind::device,
              api_failure(call, code.c_str(), base ? base + 1 : file, line));
}

void Instance::log_problem(const std::string& message) const noexcept {
  try {
    log_(LogLevel::warning, "vulkan: " + message);
  } catch (...) {  // a sink must not throw; a failing one loses the line, never the caller
  }
}

namespace {

VKAPI_ATTR VkBool32 VKAPI_CALL on_validation_message(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                     VkDebugUtilsMessageTypeFlagsEXT,
                                                     const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  if (severity & (VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)) {
    g_validation_messages.fetch_add(1);
    const std::string message = std::string("vulkan validation: ") + (data && data->pMessage ? data->pMessage : "(no message)");
    try {
      static_cast<const LogSink*>(user)->operator()(LogLevel::error, message);
    } catch (...) {  // never unwind into the driver
    }
  }
  return VK_FALSE;
}

VkDebugUtilsMessengerCreateInfoEXT messenger_info(const LogSink* log) {
  VkDebugUtilsMessengerCreateInfoEXT info{};
  info.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = on_validation_message;
  info.pUserData = const_cast<LogSink*>(log);
  return info;
}

std::string version_string(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

std::vector<VkExtensionProperties> device_extensions(VkPhysicalDevice physical) {
  std::uint32_t count = 0;
  AQV_VK_CHECK_ENUM(vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, nullptr));
  std::vector<VkExtensionProperties> list(count);
  AQV_VK_CHECK_ENUM(vkEnumerateDeviceExtensionProperties(physical, nullptr, &count, list.data()));
  list.resize(count);
  return list;
}

bool has_extension(const std::vector<VkExtensionProperties>& list, const char* name) {
  for (const auto& e : list)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

// The compute queue family to use: the first with compute and timestamps, else the first with compute.
// Returns false when there is none.
bool pick_queue_family(VkPhysicalDevice physical, std::uint32_t& family, std::uint32_t& timestamp_bits) {
  std::uint32_t count = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &count, families.data());
  bool found = false;
  for (std::uint32_t i = 0; i < count; ++i) {
    if (!(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) || families[i].queueCount == 0) continue;
    if (!found || (timestamp_bits == 0 && families[i].timestampValidBits > 0)) {
      family = i;
      timestamp_bits = families[i].timestampValidBits;
      found = true;
    }
  }
  return found;
}

std::string vendor_name(std::uint32_t id) {
  switch (id) {
    case 0x1002: return "AMD";
    case 0x1010: return "Imagination Technologies";
    case 0x106B: return "Apple";
    case 0x10DE: return "NVIDIA";
    case 0x13B5: return "ARM";
    case 0x14E4: return "Broadcom";
    case 0x5143: return "Qualcomm";
    case 0x8086: return "Intel";
    case 0x1AE0: return "Google";
    case VK_VENDOR_ID_MESA: return "Mesa";
    default: break;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "vendor 0x%04x", id);
  return buf;
}

std::string driver_version_string(const VkPhysicalDeviceProperties& p) {
  const std::uint32_t v = p.driverVersion;
  if (p.vendorID == 0x10DE)  // NVIDIA: 10.8.8.6 bits
    return std::to_string((v >> 22) & 0x3ff) + "." + std::to_string((v >> 14) & 0xff) + "." +
           std::to_string((v >> 6) & 0xff) + "." + std::to_string(v & 0x3f);
  return version_string(v);
}

}  // namespace

std::shared_ptr<Instance> Instance::create(const DeviceOptions& options) {
  std::uint32_t loader_version = VK_API_VERSION_1_0;
  auto enumerate_version =
      reinterpret_cast<PFN_vkEnumerateInstanceVersion>(vkGetInstanceProcAddr(nullptr, "vkEnumerateInstanceVersion"));
  if (!enumerate_version || enumerate_version(&loader_version) != VK_SUCCESS || loader_version < VK_API_VERSION_1_1)
    throw Error(ErrorKind::backend_unavailable, "the Vulkan loader offers only Vulkan 1.0; aquavis needs 1.1 or newer");

  std::uint32_t ext_count = 0;
  if (vkEnumerateInstanceExtensionProperties(nullptr, &ext_count, nullptr) < 0)
    throw Error(ErrorKind::backend_unavailable, "the Vulkan loader cannot list instance extensions");
  std::vector<VkExtensionProperties> exts(ext_count);
  if (vkEnumerateInstanceExtensionProperties(nullptr, &ext_count, exts.data()) < 0)
    throw Error(ErrorKind::backend_unavailable, "the Vulkan loader cannot list instance extensions");
  exts.resize(ext_count);

  std::shared_ptr<Instance> self(new Instance());
  self->validation_ = options.vulkan_validation;
  self->log_ = options.log ? options.log : LogSink(log_to_spdlog);
  std::vector<const char*> extensions, layers;
  VkInstanceCreateFlags flags = 0;
  if (has_extension(exts, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }
  VkDebugUtilsMessengerCreateInfoEXT messenger = messenger_info(&self->log_);
  if (self->validation_) {
    std::uint32_t layer_count = 0;
    vkEnumerateInstanceLayerProperties(&layer_count, nullptr);
    std::vector<VkLayerProperties> available(layer_count);
    vkEnumerateInstanceLayerProperties(&layer_count, available.data());
    bool have = false;
    for (std::uint32_t i = 0; i < layer_count && i < available.size(); ++i)
      if (std::strcmp(available[i].layerName, "VK_LAYER_KHRONOS_validation") == 0) have = true;
    if (!have)
      throw Error(ErrorKind::backend_unavailable,
                  "Vulkan validation was asked for (AQUAVIS_VULKAN_VALIDATION=1) but the layer VK_LAYER_KHRONOS_validation is not installed "
                  "(Debian: apt install vulkan-validationlayers)");
    layers.push_back("VK_LAYER_KHRONOS_validation");
    // The layer itself provides VK_EXT_debug_utils and VK_EXT_validation_features even when the loader's
    // list lacks them.
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
  }

  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "aquavis";
  app.applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.pEngineName = "aquavis";
  app.engineVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  self->api_version_ = loader_version >= VK_API_VERSION_1_2 ? VK_API_VERSION_1_2 : VK_API_VERSION_1_1;
  app.apiVersion = self->api_version_;

  // With validation on, synchronization validation too: it reports missing or wrong barriers between
  // dispatches and copies (read-after-write hazards), which the core checks do not see.
  const VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{};
  features.sType = VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT;
  features.pNext = &messenger;  // the messenger also reports problems of instance creation itself
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;

  VkInstanceCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  info.pNext = self->validation_ ? &features : nullptr;
  info.flags = flags;
  info.pApplicationInfo = &app;
  info.enabledLayerCount = std::uint32_t(layers.size());
  info.ppEnabledLayerNames = layers.data();
  info.enabledExtensionCount = std::uint32_t(extensions.size());
  info.ppEnabledExtensionNames = extensions.data();
  const VkResult r = vkCreateInstance(&info, nullptr, &self->instance_);
  if (r != VK_SUCCESS) {
    self->instance_ = VK_NULL_HANDLE;
    std::string why = "no Vulkan instance: " + api_failure("vkCreateInstance", result_name(r), "vk_instance.cpp", __LINE__);
    if (r == VK_ERROR_INCOMPATIBLE_DRIVER) why += "; no usable Vulkan driver is installed (Debian: mesa-vulkan-drivers for lavapipe)";
    throw Error(ErrorKind::backend_unavailable, why);
  }
  if (self->validation_) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(self->instance_, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw Error(ErrorKind::backend_unavailable, "validation requested but vkCreateDebugUtilsMessengerEXT is missing");
    AQV_VK_CHECK(create(self->instance_, &messenger, nullptr, &self->messenger_));
  }

  std::uint32_t count = 0;
  AQV_VK_CHECK_ENUM(vkEnumeratePhysicalDevices(self->instance_, &count, nullptr));
  std::vector<VkPhysicalDevice> all(count);
  AQV_VK_CHECK_ENUM(vkEnumeratePhysicalDevices(self->instance_, &count, all.data()));
  all.resize(count);
  for (VkPhysicalDevice physical : all) {
    VkPhysicalDeviceProperties p{};
    vkGetPhysicalDeviceProperties(physical, &p);
    std::uint32_t family = 0, bits = 0;
    if (p.apiVersion < VK_API_VERSION_1_1 || !pick_queue_family(physical, family, bits)) continue;
    self->devices_.push_back(physical);
  }
  return self;
}

Instance::~Instance() {
  if (messenger_ != VK_NULL_HANDLE) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_ != VK_NULL_HANDLE) vkDestroyInstance(instance_, nullptr);
}

PhysicalDeviceDetails query_details(VkPhysicalDevice physical) {
  PhysicalDeviceDetails d;
  VkPhysicalDeviceSubgroupProperties subgroup{};
  subgroup.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES;
  VkPhysicalDeviceMaintenance3Properties maintenance3{};
  maintenance3.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES;
  maintenance3.pNext = &subgroup;
  VkPhysicalDeviceProperties2 props2{};
  props2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
  props2.pNext = &maintenance3;
  vkGetPhysicalDeviceProperties2(physical, &props2);
  d.properties = props2.properties;
  d.subgroup_size = subgroup.subgroupSize;
  d.max_allocation = maintenance3.maxMemoryAllocationSize;
  vkGetPhysicalDeviceMemoryProperties(physical, &d.memory);
  pick_queue_family(physical, d.queue_family, d.timestamp_valid_bits);
  d.portability_subset = has_extension(device_extensions(physical), "VK_KHR_portability_subset");
  return d;
}

DeviceInfo describe(VkPhysicalDevice physical, int index) {
  const PhysicalDeviceDetails d = query_details(physical);
  const VkPhysicalDeviceProperties& p = d.properties;
  DeviceInfo info;
  info.backend = Backend::vulkan;
  info.index = index;
  info.name = p.deviceName;
  info.vendor = vendor_name(p.vendorID);
  info.api_version = version_string(p.apiVersion);
  info.driver = driver_version_string(p);
  const bool driver_props = p.apiVersion >= VK_API_VERSION_1_2 ||
                            has_extension(device_extensions(physical), VK_KHR_DRIVER_PROPERTIES_EXTENSION_NAME);
  if (driver_props) {
    VkPhysicalDeviceDriverProperties driver{};
    driver.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
    VkPhysicalDeviceProperties2 props2{};
    props2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
    props2.pNext = &driver;
    vkGetPhysicalDeviceProperties2(physical, &props2);
    std::string name(driver.driverName, strnlen(driver.driverName, VK_MAX_DRIVER_NAME_SIZE));
    std::string text(driver.driverInfo, strnlen(driver.driverInfo, VK_MAX_DRIVER_INFO_SIZE));
    if (!name.empty()) info.driver = text.empty() ? name : name + " " + text;
  }
  info.software = p.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
  info.gpu = p.deviceType == VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU ||
             p.deviceType == VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU || p.deviceType == VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU;
  for (std::uint32_t h = 0; h < d.memory.memoryHeapCount; ++h)
    if (d.memory.memoryHeaps[h].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.memory_bytes = std::max<std::uint64_t>(info.memory_bytes, d.memory.memoryHeaps[h].size);
  info.max_allocation_bytes = d.max_allocation;
  info.max_workgroup_size = p.limits.maxComputeWorkGroupInvocations;
  info.compute_units = 0;  // Vulkan core does not say
  info.subgroup_size = d.subgroup_size;
  info.timestamp_period_ns = d.timestamp_valid_bits > 0 ? double(p.limits.timestampPeriod) : 0.0;
  return info;
}

}  // namespace vk

std::vector<DeviceInfo> vulkan_devices() {
  const auto instance = vk::Instance::create(DeviceOptions{});
  std::vector<DeviceInfo> list;
  for (std::size_t i = 0; i < instance->devices().size(); ++i)
    list.push_back(vk::describe(instance->devices()[i], int(i)));
  return list;
}

}  // namespace aquavis
