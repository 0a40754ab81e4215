/* The host <-> shader ABI of the stereo-matcher family: kernels/vulkan/stereo_census.comp,
 * stereo_costs.comp, stereo_paths.comp, stereo_select.comp and host/src/vulkan/vk_stereo.cpp (see abi.h).
 * Layouts (all uint words):
 *   census  left census then right census, 2 words per pixel, [y][x] (stereo_constants.h)
 *   costs   COST_WORDS words per pixel, 4 u8 costs per word (disparity d in byte d % 4 of word d / 4);
 *           the bytes past num_disparities are 0 and never read as costs
 *   sums    SUM_WORDS words per pixel, 2 u16 sums per word (d in the low half when even); the half past
 *           an odd num_disparities holds nothing that is read
 *   output  s16 disparity x 16, 2 pixels per word in raster order (the image's own layout) */
#ifndef AQUAVIS_STEREO_ABI_H
#define AQUAVIS_STEREO_ABI_H
#include "abi.h"

#define AQV_STEREO_BINDING_LEFT 0   /* u8 left grey image */
#define AQV_STEREO_BINDING_RIGHT 1  /* u8 right grey image */
#define AQV_STEREO_BINDING_CENSUS 2 /* census words of both images */
#define AQV_STEREO_BINDING_COSTS 3  /* packed u8 cost volume */
#define AQV_STEREO_BINDING_SUMS 4   /* packed u16 aggregated costs */
#define AQV_STEREO_BINDING_OUTPUT 5 /* s16 disparity image */

#define AQV_STEREO_SPEC_LOCAL_SIZE 0
#define AQV_STEREO_SPEC_DISPARITIES 1 /* num_disparities: sizes the path kernel's private vector */
#define AQV_STEREO_SPEC_COUNT 2

/* items: invocations of the dispatch (pixels, path lines or output words); dx, dy: the path direction;
 * accumulate: 0 for the first path (writes the sums), 1 after (adds); lr_max_diff < 0: no check. */
#define AQV_STEREO_PUSH(F) \
  F(uint, width)           \
  F(uint, height)          \
  F(uint, items)           \
  F(uint, cost_words)      \
  F(uint, sum_words)       \
  F(uint, min_disparity)   \
  F(uint, p1)              \
  F(uint, p2)              \
  F(uint, p2_gradient)     \
  F(uint, outside_cost)    \
  F(uint, uniqueness)      \
  F(int, lr_max_diff)      \
  F(uint, subpixel)        \
  F(int, dx)               \
  F(int, dy)               \
  F(uint, accumulate)

#endif
