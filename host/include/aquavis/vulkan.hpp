// Vulkan-specific parts of the public interface. Everything else about the Vulkan backend is reached
// through the generic device layer (aquavis/device.hpp) with Backend::vulkan.
//
// Environment variables read by the Vulkan backend:
//   AQUAVIS_VULKAN_VALIDATION=1  enable VK_LAYER_KHRONOS_validation and a VK_EXT_debug_utils messenger;
//                                every warning or error it reports is printed to stderr as
//                                "vulkan validation: ..." and counted (see below). If the layer is not
//                                installed, enumerating or opening Vulkan devices throws
//                                Error(backend_unavailable).
//   AQUAVIS_CACHE_DIR            folder of the on-disk pipeline cache (else $XDG_CACHE_HOME/aquavis, else
//                                $HOME/.cache/aquavis).
#pragma once
#include <cstdint>

namespace aquavis {

// Number of validation warnings and errors reported so far in this process (all Vulkan instances
// together). Stays 0 when validation is off.
std::uint64_t vulkan_validation_message_count();

}  // namespace aquavis
