/* The host <-> shader ABI of the remap family: kernels/vulkan/remap_bilinear.comp and
 * host/src/vulkan/vk_remap.cpp (see abi.h). */
#ifndef AQUAVIS_REMAP_ABI_H
#define AQUAVIS_REMAP_ABI_H
#include "abi.h"

#define AQV_REMAP_BINDING_INPUT 0  /* u8 input image, as uint words */
#define AQV_REMAP_BINDING_XY 1     /* one uint per output pixel: int16 x (low half), int16 y (high half) */
#define AQV_REMAP_BINDING_FRAC 2   /* one uint16 per output pixel, two to a word */
#define AQV_REMAP_BINDING_OUTPUT 3 /* u8 output image, as uint words */

#define AQV_REMAP_SPEC_LOCAL_SIZE 0
#define AQV_REMAP_SPEC_CHANNELS 1
#define AQV_REMAP_SPEC_COUNT 2

/* in_width, in_height: the input's; items: output words (invocations). */
#define AQV_REMAP_PUSH(F) \
  F(uint, in_width)       \
  F(uint, in_height)      \
  F(uint, out_bytes)      \
  F(uint, items)

#endif
