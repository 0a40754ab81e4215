/* The host <-> shader ABI of the downscale family: kernels/vulkan/downscale_area.comp and
 * host/src/vulkan/vk_downscale.cpp (see abi.h). */
#ifndef AQUAVIS_DOWNSCALE_ABI_H
#define AQUAVIS_DOWNSCALE_ABI_H
#include "abi.h"

#define AQV_DOWNSCALE_BINDING_INPUT 0  /* u8 input image, as uint words */
#define AQV_DOWNSCALE_BINDING_OUTPUT 1 /* u8 output image, as uint words */

#define AQV_DOWNSCALE_SPEC_LOCAL_SIZE 0
#define AQV_DOWNSCALE_SPEC_CHANNELS 1
#define AQV_DOWNSCALE_SPEC_COUNT 2

/* width, height: the input's; items: output words (invocations). */
#define AQV_DOWNSCALE_PUSH(F) \
  F(uint, width)              \
  F(uint, height)             \
  F(uint, pixels)             \
  F(uint, items)              \
  F(uint, out_width)          \
  F(uint, out_height)         \
  F(uint, out_bytes)          \
  F(uint, factor)

#endif
