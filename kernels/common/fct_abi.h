/* The host <-> shader ABI of the FCT family: kernels/vulkan/fct_integral.comp, kernels/vulkan/fct_samples.comp
 * and host/src/vulkan/vk_fct.cpp (see abi.h). */
#ifndef AQUAVIS_FCT_ABI_H
#define AQUAVIS_FCT_ABI_H
#include "abi.h"

#define AQV_FCT_BINDING_FRAME 0    /* u8 frame, C channels, as uint words */
#define AQV_FCT_BINDING_STATIC 1   /* feature bank, coarse and fine offsets (written at creation) */
#define AQV_FCT_BINDING_INTEGRAL 2 /* uint32 integral image, [(h+1)][(w+1)] */
#define AQV_FCT_BINDING_INPUTS 3   /* per frame: terms, positive and negative offsets */
#define AQV_FCT_BINDING_RESULTS 4  /* header, scores, valid flags, features */

#define AQV_FCT_SPEC_LOCAL_SIZE 0
#define AQV_FCT_SPEC_CHANNELS 1 /* fct_integral: frame channels, 1 or 3 */
#define AQV_FCT_SPEC_STEP 2     /* fct_integral: AQV_FCT_INTEGRAL_*; fct_samples: AQV_FCT_SAMPLES_* */
#define AQV_FCT_SPEC_COUNT 3

#define AQV_FCT_INTEGRAL_ROWS 0
#define AQV_FCT_INTEGRAL_COLUMNS 1

#define AQV_FCT_SAMPLES_SCORE_COARSE 0
#define AQV_FCT_SAMPLES_SCORE_FINE 1
#define AQV_FCT_SAMPLES_BEST_COARSE 2
#define AQV_FCT_SAMPLES_BEST_FINE 3
#define AQV_FCT_SAMPLES_FEATURES 4

/* The results header: words 0..5, padded to AQV_FCT_HEADER_WORDS. */
#define AQV_FCT_HEADER_COARSE_X 0
#define AQV_FCT_HEADER_COARSE_Y 1
#define AQV_FCT_HEADER_BEST_X 2
#define AQV_FCT_HEADER_BEST_Y 3
#define AQV_FCT_HEADER_COARSE_SCORE 4
#define AQV_FCT_HEADER_SCORE 5
#define AQV_FCT_HEADER_WORDS 8

/* width, height: the frame's; items: invocations; count: offsets of the list at word list_offset;
 * features: m; scores_offset, valid_offset, values_offset: results words; score_offset: the terms'
 * summed offset. */
#define AQV_FCT_PUSH(F)    \
  F(uint, width)           \
  F(uint, height)          \
  F(uint, items)           \
  F(uint, count)           \
  F(int, box_w)            \
  F(int, box_h)            \
  F(int, start_x)          \
  F(int, start_y)          \
  F(uint, features)        \
  F(uint, list_offset)     \
  F(uint, scores_offset)   \
  F(uint, base_from_best)  \
  F(uint, valid_offset)    \
  F(uint, values_offset)   \
  F(float, score_offset)

#endif
