/* The host <-> shader ABI of the siam-features family: kernels/vulkan/siam_features.comp and
 * host/src/vulkan/vk_siam_features.cpp (see abi.h). */
#ifndef AQUAVIS_SIAM_FEATURES_ABI_H
#define AQUAVIS_SIAM_FEATURES_ABI_H
#include "abi.h"

#define AQV_SIAM_FEATURES_BINDING_FRAME 0 /* u8 frame, as uint words */
#define AQV_SIAM_FEATURES_BINDING_CROPS 1 /* [crop][x0, y0, step_x, step_y] int32 */
#define AQV_SIAM_FEATURES_BINDING_MAPS 2  /* the output tensor, [crop][channel][y][x] */

/* The workgroup size is fixed in the shader (AQV_SIAM_FEATURES_LOCAL_SIZE); id 0 is in the host's
 * pipeline key only. */
#define AQV_SIAM_FEATURES_SPEC_LOCAL_SIZE 0
#define AQV_SIAM_FEATURES_SPEC_CHANNELS 1 /* 1 grey, 3 B,G,R */
#define AQV_SIAM_FEATURES_SPEC_COUNT 2

/* Cells per side of a workgroup's tile, and its invocations (one per cell row: 4 x 4 x AQV_SIAM_CELL). */
#define AQV_SIAM_FEATURES_TILE_CELLS 4
#define AQV_SIAM_FEATURES_LOCAL_SIZE 128

/* width, height: the frame's; cells per crop side; tiles per crop row and per crop; groups: workgroups;
 * fill: the colour of neighbours outside the frame. */
#define AQV_SIAM_FEATURES_PUSH(F) \
  F(uint, width)                  \
  F(uint, height)                 \
  F(uint, cells)                  \
  F(uint, tiles_x)                \
  F(uint, tiles_per_crop)         \
  F(uint, groups)                 \
  F(uint, fill_b)                 \
  F(uint, fill_g)                 \
  F(uint, fill_r)

#endif
