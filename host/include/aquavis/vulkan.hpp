// Vulkan-specific parts of the public interface. Everything else about the Vulkan backend is reached
// through the generic device layer (aquavis/device.hpp) with Backend::vulkan.
//
// Validation: DeviceOptions::vulkan_validation (AQUAVIS_VULKAN_VALIDATION=1 through
// DeviceOptions::from_environment) enables VK_LAYER_KHRONOS_validation and a VK_EXT_debug_utils messenger;
// every warning or error it reports goes to the options' log sink as "vulkan validation: ..." and is
// counted (see below). If the layer is not installed, opening a Vulkan device throws
// Error(backend_unavailable). The pipeline cache lives in DeviceOptions::cache_dir.
#pragma once
#include <cstdint>

namespace aquavis {

// Number of validation warnings and errors reported so far in this process (all Vulkan instances
// together). Stays 0 when validation is off.
std::uint64_t vulkan_validation_message_count();

}  // namespace aquavis
