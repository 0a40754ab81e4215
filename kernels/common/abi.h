/* What the families' host <-> shader ABI headers (<family>_abi.h) share. Each of those holds, for one
 * family of Vulkan kernels (its .comp files in kernels/vulkan) and its host code
 * (host/src/vulkan/vk_<family>.cpp): its descriptor binding numbers, its specialisation-constant ids
 * (and the values some of them take) and its push-constant block as an X-macro, AQV_<FAMILY>_PUSH(F),
 * calling F(type, name) for every member in block order; type is uint, int or float (all 32-bit, so
 * member i sits at byte 4 i in the GLSL block and in the C++ struct; host/src/vulkan/vk_abi.hpp expands
 * the list for C++ and checks that). Only #defines and C comments: valid in C++, GLSL and OpenCL C.
 *
 * In GLSL:  layout(push_constant) uniform Push { AQV_DOWNSCALE_PUSH(AQV_GLSL_PUSH_MEMBER) } pc; */
#ifndef AQUAVIS_ABI_H
#define AQUAVIS_ABI_H

#define AQV_GLSL_PUSH_MEMBER(type, name) type name;

#endif
