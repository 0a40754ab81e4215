/* The host <-> shader ABI of the background-model family: kernels/vulkan/background_update.comp and
 * host/src/vulkan/vk_background.cpp (see abi.h). */
#ifndef AQUAVIS_BACKGROUND_ABI_H
#define AQUAVIS_BACKGROUND_ABI_H
#include "abi.h"

#define AQV_BG_BINDING_FRAME 0    /* u8 frame, C channels, as uint words */
#define AQV_BG_BINDING_MASK 1     /* u8 mask, as uint words */
#define AQV_BG_BINDING_WEIGHT 2   /* weight [k][i] */
#define AQV_BG_BINDING_VARIANCE 3 /* variance [k][i] */
#define AQV_BG_BINDING_MEAN 4     /* mean [k][c][i] */

#define AQV_BG_SPEC_LOCAL_SIZE 0 /* a multiple of 4 */
#define AQV_BG_SPEC_CHANNELS 1   /* C, 1 or 3 */
#define AQV_BG_SPEC_COMPONENTS 2 /* K: 3..5 for GMM, 1 for GBM */
#define AQV_BG_SPEC_METHOD 3     /* AQV_BG_METHOD_* (background_constants.h) */
#define AQV_BG_SPEC_SHADOWS 4    /* 1: foreground shadows get shadow_label (BackgroundParams::shadows) */
#define AQV_BG_SPEC_COUNT 5

/* The frame's constants: reference::background_constants. */
#define AQV_BG_PUSH(F)  \
  F(uint, width)        \
  F(uint, height)       \
  F(uint, pixels)       \
  F(uint, items)        \
  F(float, alpha)       \
  F(float, match2)      \
  F(float, ratio)       \
  F(float, var0)        \
  F(float, var_min)     \
  F(float, weight0)     \
  F(float, foreground_factor) \
  F(float, shadow_tau)  \
  F(uint, shadow_label)

#endif
