// The host side of the Vulkan kernels' ABI: every family's bindings, specialisation-constant ids and
// push-constant block come from its header in kernels/common (*_abi.h, see abi.h there), which the
// family's shaders include too. This file expands a push-constant X-macro into a C++ struct (with
// compile-time layout checks) and describes the one pipeline layout that all families share.
#pragma once
#include <vulkan/vulkan.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <initializer_list>


// A push-constant member of a family's X-macro, as C++ declares it.
#define AQV_VK_PUSH_TYPE_uint std::uint32_t
#define AQV_VK_PUSH_TYPE_int std::int32_t
#define AQV_VK_PUSH_TYPE_float float
#define AQV_VK_PUSH_MEMBER(type, name) AQV_VK_PUSH_TYPE_##type name = 0;
#define AQV_VK_PUSH_INDEX(type, name) name,
#define AQV_VK_PUSH_ONE(type, name) +1
#define AQV_VK_PUSH_OFFSET(type, name) \
  static_assert(offsetof(Block, name) == 4 * member::name, "push-constant member " #name " is not at 4 x its index");

// Declares `struct Name` with the members of the X-macro LIST (e.g. AQV_DOWNSCALE_PUSH), in order, and
// checks that it has the layout of the GLSL block the same list gives: 32-bit members, member i at byte
// 4 i, no padding, within the shared layout's push-constant range.
#define AQV_VK_PUSH_STRUCT(Name, LIST)                                                                   \
  struct Name {                                                                                          \
    LIST(AQV_VK_PUSH_MEMBER)                                                                             \
  };                                                                                                     \
  namespace Name##_layout {                                                                              \
  using Block = Name;                                                                                    \
  namespace member {                                                                                     \
  enum : std::size_t { LIST(AQV_VK_PUSH_INDEX) aqv_members_ };                                           \
  }                                                                                                      \
  static_assert(sizeof(Block) == 4 * member::aqv_members_, #Name " has padding");                       \
  static_assert(sizeof(Block) <= ::aquavis::vk::layout_push_bytes, #Name " exceeds the push-constant range"); \
  LIST(AQV_VK_PUSH_OFFSET)                                                                               \
  }

namespace aquavis::vk {

// The descriptor-set layout and push-constant range of every pipeline on the device: one layout shared by
// all families, a union large enough for each. Its bindings are sized for MSRCR (the family with the most;
// vk_msrcr.cpp checks its header against them), by number: 0..8 storage buffers, 9 a uniform buffer,
// 10..15 uniform texel buffers. The other families bind storage buffers only, at numbers their headers
// give from 0 up (checked by storage_bindings in their vk_<family>.cpp). The push-constant range is the
// 128 bytes every Vulkan device offers (maxPushConstantsSize >= 128); AQV_VK_PUSH_STRUCT checks each
// family's block against it and every dispatch pushes its own family's block from offset 0. So a new
// family needs no edit here unless it wants a kind of binding the union lacks.
constexpr std::uint32_t layout_bindings = 16;
constexpr std::uint32_t layout_uniform_buffer = 9;
constexpr std::uint32_t layout_first_texel_buffer = 10;
constexpr std::uint32_t layout_push_bytes = 128;

constexpr VkDescriptorType descriptor_type(std::uint32_t binding) {
  if (binding == layout_uniform_buffer) return VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  if (binding >= layout_first_texel_buffer) return VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
  return VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
}

// True when `bindings` are distinct storage-buffer bindings of the shared layout.
constexpr bool storage_bindings(std::initializer_list<std::uint32_t> bindings) {
  for (auto a = bindings.begin(); a != bindings.end(); ++a) {
    if (*a >= layout_bindings || descriptor_type(*a) != VK_DESCRIPTOR_TYPE_STORAGE_BUFFER) return false;
    for (auto b = bindings.begin(); b != a; ++b)
      if (*a == *b) return false;
  }
  return true;
}

}  // namespace aquavis::vk
