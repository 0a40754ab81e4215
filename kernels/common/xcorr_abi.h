/* The host <-> shader ABI of the cross-correlation family: kernels/vulkan/xcorr.comp and
 * host/src/vulkan/vk_xcorr.cpp (see abi.h). */
#ifndef AQUAVIS_XCORR_ABI_H
#define AQUAVIS_XCORR_ABI_H
#include "abi.h"

#define AQV_XCORR_BINDING_TEMPLATE 0 /* float tensors [n][c][y][x] */
#define AQV_XCORR_BINDING_SEARCH 1
#define AQV_XCORR_BINDING_OUTPUT 2

#define AQV_XCORR_SPEC_LOCAL_SIZE 0
#define AQV_XCORR_SPEC_MODE 1             /* AQV_XCORR_MODE_* */
#define AQV_XCORR_SPEC_TEMPLATE_H 2
#define AQV_XCORR_SPEC_TEMPLATE_W 3
#define AQV_XCORR_SPEC_TILE_W 4           /* output columns per tile (invocations across) */
#define AQV_XCORR_SPEC_TILE_ROWS 5        /* invocation rows per tile (4 output rows each) */
#define AQV_XCORR_SPEC_PLANES_PER_GROUP 6 /* output planes per workgroup (up-channel) */
#define AQV_XCORR_SPEC_SPLIT 7            /* channel slices (up-channel) */
#define AQV_XCORR_SPEC_SHARED_FLOATS 8
#define AQV_XCORR_SPEC_COUNT 9

#define AQV_XCORR_MODE_DEPTHWISE 0
#define AQV_XCORR_MODE_UP_CHANNEL 1

/* channels: C; out_channels: output planes per map; groups: workgroups; template_map_floats: floats per
 * template map (0: shared); plane_groups: workgroups per map and tile. */
#define AQV_XCORR_PUSH(F)      \
  F(uint, channels)            \
  F(uint, out_channels)        \
  F(uint, search_h)            \
  F(uint, search_w)            \
  F(uint, out_h)               \
  F(uint, out_w)               \
  F(uint, tiles_x)             \
  F(uint, tiles_per_plane)     \
  F(uint, groups)              \
  F(uint, template_map_floats) \
  F(uint, plane_groups)

#endif
