/* The host <-> shader ABI of the debayer family: kernels/vulkan/debayer_bilinear.comp and
 * host/src/vulkan/vk_debayer.cpp (see abi.h). */
#ifndef AQUAVIS_DEBAYER_ABI_H
#define AQUAVIS_DEBAYER_ABI_H
#include "abi.h"

#define AQV_DEBAYER_BINDING_INPUT 0  /* u8 Bayer mosaic, one channel, as uint words */
#define AQV_DEBAYER_BINDING_OUTPUT 1 /* u8 BGR image, as uint words */

#define AQV_DEBAYER_SPEC_LOCAL_SIZE 0
#define AQV_DEBAYER_SPEC_COUNT 1

/* table: the layout's AQV_BAYER_TABLE_* (rectify_constants.h); items: output words (invocations). */
#define AQV_DEBAYER_PUSH(F) \
  F(uint, width)            \
  F(uint, height)           \
  F(uint, out_bytes)        \
  F(uint, items)            \
  F(uint, table)

#endif
